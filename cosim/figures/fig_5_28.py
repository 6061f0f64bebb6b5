"""Fig 5.28: capacitor-based activation for several capacitors (Table 5.4 lock, 25 N):
the 40 V supply in series with the capacitor (discharged in stand-by through R_high)
drives the coil until i_safe. Capacitors (not listed beyond 500 uF): 100, 250, 500 and
1000 uF."""

from __future__ import annotations

from ..figure import FigureData, Panel
from ..thesis_data import values
from ._activation import activation_run, outcome

FIGURE = "5.28"
TITLE = "Capacitor-based activation for several capacitors (Table 5.4, 25 N)"
CAPACITORS = (100e-6, 250e-6, 500e-6, 1000e-6)


def compute(fast: bool = False) -> FigureData:
    s = values("settings_text")
    curves, notes = [], {}
    for C in CAPACITORS:
        c, res = activation_run(FIGURE, f"C = {C * 1e6:g} uF", s["F_ex_capacitor"], "capacitor", fast, C=C)
        curves.append(c)
        notes.update({f"C={C * 1e6:g}uF: {k}": val for k, val in outcome(res).items()})
    return FigureData(FIGURE, TITLE, "time", "time since 5 ms before the step (ms)", curves,
                      [Panel("x", "x (mm)", scale=1e3, xscale=1e3), Panel("i", "i (mA)", scale=1e3, xscale=1e3)],
                      notes)
