"""Fig 5.32: inductor-based activation (L_s = 0.1 H charged to i_2 = 0.5 A) for several
external forces (Table 5.4 lock), with the physical flux-linkage junction and, for
comparison, the thesis's energy junction (5.68). Forces (not listed): 10, 15, 20 N."""

from __future__ import annotations

from ..figure import FigureData, Panel
from ..thesis_data import values
from ._activation import activation_run, outcome

FIGURE = "5.32"
TITLE = "Inductor-based activation (Table 5.4, L_s = 0.1 H, i_2 = 0.5 A)"
FORCES = (10.0, 15.0, 20.0)


def compute(fast: bool = False) -> FigureData:
    s = values("settings_text")
    curves, notes = [], {}
    for junction in ("flux", "energy"):
        for F in FORCES:
            c, res = activation_run(FIGURE, f"F_ex = {F:g} N, {junction} junction", F, "inductor", fast,
                                    L_s=s["L_s"], i_2=s["i_2"], junction=junction)
            curves.append(c)
            notes.update({f"{junction} F_ex={F:g}: {k}": val for k, val in outcome(res).items()})
            notes[f"{junction} F_ex={F:g}: E_spark_J"] = res.summary["E_spark"]
    return FigureData(FIGURE, TITLE, "time", "time since 5 ms before the step (ms)", curves,
                      [Panel("x", "x (mm)", scale=1e3, xscale=1e3), Panel("i", "i (mA)", scale=1e3, xscale=1e3)],
                      notes)
