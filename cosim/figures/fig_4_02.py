"""Fig 4.2: end-effector path under ICMAR (the reach of Fig 4.1): nearly straight
although the regulation is in joint space."""

from __future__ import annotations

from ..gallery.arm import reach_curve
from ..gallery.figure import FigureData, Panel
from .fig_4_01 import ch4_notes, icmar

FIGURE = "4.2"
TITLE = "End-effector path under ICMAR"

__all__ = ["FIGURE", "TITLE", "compute"]


def compute(fast: bool = False) -> FigureData:
    _, traj, s = icmar(fast)
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time (s)",
        [reach_curve("ICMAR", traj)],
        [Panel("y_e", "y (m)", x="x_e", xlabel="x (m)", equal_aspect=True)],
        ch4_notes("icmar", s),
    )
