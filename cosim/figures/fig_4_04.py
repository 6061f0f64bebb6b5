"""Fig 4.4: the duality of ICMAR between a straight path and a bell-shaped speed
profile, over the damping sets of Table 4.1: the straighter the path, the more
symmetric the bell. Measured as the Spearman rank correlation between straightness
and asymmetry ``|ln(t_accel / t_decel)|`` over the sets (whole movement and main bell),
and between straightness and the gap of the peak-to-mean speed ratio to minimum jerk's
under the same speed window (1.739)."""

from __future__ import annotations

import numpy as np
from scipy.stats import spearmanr

from arm.metrics import minimum_jerk_reference

from ..gallery.arm import reach_curve, table_ref
from ..gallery.figure import FigureData, Panel
from .fig_4_01 import asymmetry, ch4_notes, icmar

FIGURE = "4.4"
TITLE = "Duality of straight path and bell-shaped speed under ICMAR (Table 4.1)"

__all__ = ["FIGURE", "TITLE", "compute", "SETS"]

SETS = ("c_set_one", "c_set_two", "c_set_three", "c_set_four")


def compute(fast: bool = False) -> FigureData:
    curves, notes, straight, asym, bell, ptm = [], {}, [], [], [], []
    mj = minimum_jerk_reference()["peak_to_mean"]
    for c_set in SETS:
        _, traj, s = icmar(fast, (f"controller.C={table_ref('table_4_1', c_set)}",))
        label = c_set.replace("c_set_", "set ")
        curves.append(reach_curve(label, traj))
        notes.update(ch4_notes(label, s))
        straight.append(s["straightness"])
        asym.append(asymmetry(s))
        bell.append(s["bell_peak_fraction"])
        ptm.append(abs(s["peak_to_mean"] - mj))
    notes["spearman_straightness_vs_asymmetry"] = float(spearmanr(straight, asym).statistic)
    notes["spearman_straightness_vs_bell_asymmetry"] = float(
        spearmanr(straight, [abs(np.log(b / (1 - b))) for b in bell]).statistic
    )
    notes["bell_peak_fraction_spread"] = float(max(bell) - min(bell))
    notes["minimum_jerk.peak_to_mean"] = mj
    notes["spearman_straightness_vs_peak_to_mean_gap"] = float(spearmanr(straight, ptm).statistic)
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time (s)",
        curves,
        [
            Panel("speed", "end-effector speed (m/s)"),
            Panel("y_e", "y (m)", x="x_e", xlabel="x (m)", equal_aspect=True),
        ],
        notes,
    )
