"""Fig 6.9: armature position for different external forces - the lab test of Fig 6.7
with 40, 60, 80 and 120 N on the weight platform (the thesis does not give its
forces). Larger forces pull the armature further before the activated force wins.
Lumped model."""

from __future__ import annotations

from ..gallery.figure import Curve, FigureData, Panel
from .fig_6_07 import lab_run

FIGURE = "6.9"
TITLE = "Armature position for different external forces (lumped)"
FORCES = (40.0, 60.0, 80.0, 120.0)


def compute(fast: bool = False) -> FigureData:
    curves, notes = [], {}
    for F in FORCES:
        res = lab_run(fast, "run.stop_time=0.16", f"load.F={F}")
        keep = res.time >= 0.095
        curves.append(Curve(f"F_ex = {F:g} N", res.time[keep] - 0.1, {"x": res.columns["x"][keep]}))
        notes[f"F_ex={F:g}: x_max_m"] = res.summary["x_max"]
        notes[f"F_ex={F:g}: held"] = res.summary["held"]
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time since the weights act (ms)",
        curves,
        [Panel("x", "x (mm)", scale=1e3, xscale=1e3)],
        notes,
    )
