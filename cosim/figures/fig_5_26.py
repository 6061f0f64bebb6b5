"""Fig 5.26: gap profiles of the Table 5.4 lock with 40 V direct activation for several
external forces. The thesis does not list them; we use 10, 15, 20 and 30 N."""

from __future__ import annotations

from ..figure import FigureData, Panel
from ..thesis_data import values
from ._activation import activation_run, outcome

FIGURE = "5.26"
TITLE = "Gap for several external forces (Table 5.4, 40 V)"
FORCES = (10.0, 15.0, 20.0, 30.0)


def compute(fast: bool = False) -> FigureData:
    v = values("table_5_4")
    curves, notes = [], {}
    for F in FORCES:
        c, res = activation_run(FIGURE, f"F_ex = {F:g} N", F, "direct", fast, V_up=v["V_up"])
        curves.append(c)
        notes.update({f"F_ex={F:g}: {k}": val for k, val in outcome(res).items()})
    return FigureData(FIGURE, TITLE, "time", "time since 5 ms before the step (ms)", curves,
                      [Panel("x", "x (mm)", scale=1e3, xscale=1e3), Panel("i", "i (mA)", scale=1e3, xscale=1e3)],
                      notes)
