"""Fig 5.29: capacitor-based activation (C = 500 uF, 40 V) for several external forces
(Table 5.4 lock). Forces (not listed beyond 25 N): 10, 15, 20 and 25 N."""

from __future__ import annotations

from ..figure import FigureData, Panel
from ..thesis_data import values
from ._activation import activation_run, outcome

FIGURE = "5.29"
TITLE = "Capacitor-based activation for several forces (Table 5.4, 500 uF)"
FORCES = (10.0, 15.0, 20.0, 25.0)


def compute(fast: bool = False) -> FigureData:
    s = values("settings_text")
    curves, notes = [], {}
    for F in FORCES:
        c, res = activation_run(FIGURE, f"F_ex = {F:g} N", F, "capacitor", fast, C=s["C"])
        curves.append(c)
        notes.update({f"F_ex={F:g}: {k}": val for k, val in outcome(res).items()})
    return FigureData(FIGURE, TITLE, "time", "time since 5 ms before the step (ms)", curves,
                      [Panel("x", "x (mm)", scale=1e3, xscale=1e3), Panel("i", "i (mA)", scale=1e3, xscale=1e3)],
                      notes)
