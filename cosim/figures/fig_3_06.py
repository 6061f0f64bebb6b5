"""Fig 3.6: end-effector speeds of the active-Jacobian and the simple Jacobian transpose
controllers of Fig 3.5."""

from __future__ import annotations

from ..gallery.arm import reach_curve
from ..gallery.figure import FigureData, Panel
from .fig_3_03 import active, ch3_notes, simple

FIGURE = "3.6"
TITLE = "End-effector speeds, active-Jacobian against simple Jacobian transpose"

__all__ = ["FIGURE", "TITLE", "compute"]


def compute(fast: bool = False) -> FigureData:
    _, ta, sa = active(fast)
    _, ts, ss = simple(fast)
    notes = ch3_notes(sa, ss)
    notes["active_jt.v_peak"] = sa["v_peak"]
    notes["simple_jt.v_peak"] = ss["v_peak"]
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time (s)",
        [
            reach_curve("active JT", ta, quantities=("speed",)),
            reach_curve("simple JT", ts, quantities=("speed",)),
        ],
        [Panel("speed", "end-effector speed (m/s)")],
        notes,
    )
