"""Fig 2.9: detailed speed profile of the reach towards P_1 with w2 = 0.99 (damping set
one), beside the minimum-jerk profile of the same distance and duration (its settling
time): the Jacobian transpose profile is not bell-shaped (early peak)."""

from __future__ import annotations

import numpy as np

from arm.metrics import minimum_jerk_reference

from ..arm_case import thesis_value
from ..gallery.arm import metric_notes, reach_curve
from ..gallery.figure import Curve, FigureData, Panel
from .fig_2_03 import ch2_run

FIGURE = "2.9"
TITLE = "Detailed speed profile towards P_1, w2 = 0.99, against minimum jerk"

__all__ = ["FIGURE", "TITLE", "compute"]


def compute(fast: bool = False) -> FigureData:
    w2 = thesis_value("ch2_controller", "w2_fig_2_9")
    _, traj, s = ch2_run("P_1", "c_set_one", w2, fast)
    T = s["settling_time"] if np.isfinite(s["settling_time"]) else traj.t[-1]
    curve = reach_curve(f"w2 = {w2:g}", traj, quantities=("speed",), t_max=T)
    L = float(np.hypot(*(np.asarray(s["x_d"]) - np.asarray(s["x_0"]))))
    tau = curve.x / T
    mj = L / T * (30 * tau**2 - 60 * tau**3 + 30 * tau**4)
    notes = metric_notes(f"w2={w2:g}", s)
    # the same speed window as the measured profile's (1.875 over the whole movement)
    notes["minimum_jerk.peak_to_mean"] = minimum_jerk_reference()["peak_to_mean"]
    notes["minimum_jerk.t_peak"] = T / 2
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time (s)",
        [curve, Curve("minimum jerk, same distance and duration", curve.x, {"speed": mj})],
        [Panel("speed", "end-effector speed (m/s)")],
        notes,
    )
