"""Fig 5.25: gap profiles of the Table 5.4 lock for several high voltages of direct
activation. The thesis lists neither the voltages nor, for this figure, the force; we
use 20, 30, 40 and 60 V on a 20 N step (Table 5.4's 80 N is not recovered by any of
them: docs/thesis-notes.md)."""

from __future__ import annotations

from ..figure import FigureData, Panel
from ._activation import activation_run, outcome

FIGURE = "5.25"
TITLE = "Gap for several activation voltages (Table 5.4, 20 N)"
VOLTAGES = (20.0, 30.0, 40.0, 60.0)
FORCE = 20.0


def compute(fast: bool = False) -> FigureData:
    curves, notes = [], {}
    for V in VOLTAGES:
        c, res = activation_run(FIGURE, f"V_up = {V:g} V", FORCE, "direct", fast, V_up=V)
        curves.append(c)
        notes.update({f"V_up={V:g}: {k}": val for k, val in outcome(res).items()})
    return FigureData(FIGURE, TITLE, "time", "time since 5 ms before the step (ms)", curves,
                      [Panel("x", "x (mm)", scale=1e3, xscale=1e3), Panel("i", "i (mA)", scale=1e3, xscale=1e3)],
                      notes)
