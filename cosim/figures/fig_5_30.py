"""Fig 5.30: current right after joining the supplementary inductor, against its stand-by
current i_2, for several L_s, with L_c = 20 H: the thesis's energy rule (5.69, i_1 << i_2)
and the physical flux-linkage rule, both from ``cosim.lumped.reference.junction_current``."""

from __future__ import annotations

import numpy as np

from ..gallery.figure import Curve, FigureData, Panel
from ..lumped.coil import CoilParams
from ..lumped.reference import junction_current
from ..thesis_data import values

FIGURE = "5.30"
TITLE = "Activation current after the inductor join (L_c = 20 H)"
INDUCTORS = (0.05, 0.1, 0.5, 1.0)


def compute(fast: bool = False) -> FigureData:
    s = values("settings_text")
    L_c = s["L_c_fig_5_30"]
    # a coil with static inductance L_c: N = 870, A_eq = 0.0016 m^2, l from L_c
    N, A = 870.0, 0.0016
    coil = CoilParams(N=N, A_eq=A, l=4e-7 * np.pi * N**2 * A / L_c, x0=0.0, R_c=54.5, m=1.58)
    i2 = np.linspace(0.0, 2.0, 21 if fast else 81)
    curves, notes = [], {}
    for L_s in INDUCTORS:
        for rule in ("energy", "flux"):
            ia = np.array([junction_current(coil, 0.0, np.zeros(0), 0.0, L_s, v, rule)[1] for v in i2])
            curves.append(Curve(f"L_s = {L_s:g} H, {rule}", i2, {"i_a": ia}))
        notes[f"L_s={L_s:g}: energy 5.69 slope"] = float(np.sqrt(L_s / (L_c + L_s)))
        notes[f"L_s={L_s:g}: flux slope"] = float(L_s / (L_c + L_s))
    return FigureData(FIGURE, TITLE, "i_2", "i_2 (A)", curves, [Panel("i_a", "i_a (mA)", scale=1e3)], notes)
