"""Fig 3.5: end-effector paths of the active-Jacobian (passive torso joint) and the
simple Jacobian transpose controller (every joint actuated) with the same K and C."""

from __future__ import annotations

from ..gallery.arm import reach_curve
from ..gallery.figure import FigureData, Panel
from .fig_3_03 import active, ch3_notes, simple

FIGURE = "3.5"
TITLE = "End-effector paths, active-Jacobian against simple Jacobian transpose"

__all__ = ["FIGURE", "TITLE", "compute"]


def compute(fast: bool = False) -> FigureData:
    _, ta, sa = active(fast)
    _, ts, ss = simple(fast)
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time (s)",
        [reach_curve("active JT", ta), reach_curve("simple JT", ts)],
        [Panel("y_e", "y (m)", x="x_e", xlabel="x (m)", equal_aspect=True)],
        ch3_notes(sa, ss),
    )
