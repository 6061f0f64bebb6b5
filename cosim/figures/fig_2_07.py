"""Fig 2.7: angle of the first joint during the reach towards P_1 for every line weight
w2, for damping set one (upper panel) and set two (lower panel) of Table 2.2."""

from __future__ import annotations

from ..arm_case import thesis_value
from ..gallery.arm import reach_curve
from ..gallery.figure import FigureData, Panel
from .fig_2_03 import ch2_run, w2_label

FIGURE = "2.7"
TITLE = "First joint angle towards P_1 for the two damping sets"

__all__ = ["FIGURE", "TITLE", "compute"]


def compute(fast: bool = False) -> FigureData:
    curves, notes = [], {}
    for c_set, word in (("c_set_one", "set_one"), ("c_set_two", "set_two")):
        for w2 in thesis_value("ch2_controller", "w2_sweep"):
            _, traj, _ = ch2_run("P_1", c_set, w2, fast)
            curves.append(
                reach_curve(f"{word.replace('_', ' ')}, {w2_label(w2)}", traj, quantities=(f"q1:q1_{word}",))
            )
            notes[f"{word}.w2={w2:g}.q1_final_deg"] = float(curves[-1].y[f"q1_{word}"][-1])
    panels = [Panel("q1_set_one", "q1 (deg), set one"), Panel("q1_set_two", "q1 (deg), set two")]
    return FigureData(FIGURE, TITLE, "time", "time (s)", curves, panels, notes)
