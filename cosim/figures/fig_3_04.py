"""Fig 3.4: end-effector speed of the active-Jacobian transpose reach of Fig 3.3."""

from __future__ import annotations

from ..gallery.arm import reach_curve
from ..gallery.figure import FigureData, Panel
from .fig_3_03 import active, ch3_notes

FIGURE = "3.4"
TITLE = "End-effector speed, active-Jacobian transpose controller"

__all__ = ["FIGURE", "TITLE", "compute"]


def compute(fast: bool = False) -> FigureData:
    _, traj, s = active(fast)
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time (s)",
        [reach_curve("active JT", traj, quantities=("speed", "q1"))],
        [Panel("speed", "end-effector speed (m/s)"), Panel("q1", "passive joint q1 (deg)")],
        ch3_notes(s),
    )
