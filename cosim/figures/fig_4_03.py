"""Fig 4.3: speed profiles and end-effector paths of ICMAR and of the joint-space PD
controller (4.26) with the same K and C."""

from __future__ import annotations

from ..gallery.arm import reach_curve
from ..gallery.figure import FigureData, Panel
from .fig_4_01 import asymmetry, ch4_notes, icmar, pd

FIGURE = "4.3"
TITLE = "ICMAR against joint-space PD: speed and path"

__all__ = ["FIGURE", "TITLE", "compute"]


def compute(fast: bool = False) -> FigureData:
    _, ti, si = icmar(fast)
    _, tp, sp = pd(fast)
    notes = {**ch4_notes("icmar", si), **ch4_notes("joint_pd", sp)}
    notes["icmar_more_symmetric_than_pd"] = bool(asymmetry(si) < asymmetry(sp))
    notes["icmar_straighter_than_pd"] = bool(si["straightness"] < sp["straightness"])
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time (s)",
        [reach_curve("ICMAR", ti), reach_curve("joint PD", tp)],
        [
            Panel("speed", "end-effector speed (m/s)"),
            Panel("y_e", "y (m)", x="x_e", xlabel="x (m)", equal_aspect=True),
        ],
        notes,
    )
