"""Fig 2.8: variability of all joint angles for the reach towards P_2 with the line
weight of Fig 2.8 (``w2_fig_2_8`` = 0.95), damping sets one and two of Table 2.2."""

from __future__ import annotations

import numpy as np

from ..arm_case import thesis_value
from ..gallery.arm import reach_curve
from ..gallery.figure import FigureData, Panel
from .fig_2_03 import ch2_run

FIGURE = "2.8"
TITLE = "Joint angles towards P_2 for the two damping sets, w2 = 0.95"

__all__ = ["FIGURE", "TITLE", "compute"]


def compute(fast: bool = False) -> FigureData:
    w2 = thesis_value("ch2_controller", "w2_fig_2_8")
    curves, notes, finals = [], {}, {}
    for c_set in ("c_set_one", "c_set_two"):
        arm, traj, s = ch2_run("P_2", c_set, w2, fast)
        label = c_set.replace("c_set_", "set ")
        curves.append(reach_curve(label, traj, quantities=tuple(f"q{j + 1}" for j in range(arm.n))))
        finals[c_set] = np.degrees(traj.q[-1])
        notes[f"{label}.q_final_deg"] = [round(float(v), 4) for v in finals[c_set]]
        notes[f"{label}.final_error_m"] = s["final_error"]
    notes["largest_final_joint_difference_deg"] = float(np.abs(finals["c_set_one"] - finals["c_set_two"]).max())
    panels = [Panel(f"q{j + 1}", f"q{j + 1} (deg)") for j in range(len(finals["c_set_one"]))]
    return FigureData(FIGURE, TITLE, "time", "time (s)", curves, panels, notes)
