"""Fig 5.15: the sensing signal of the Table 5.3 case: noise-free V_sens and the noisy
samples the detector sees (seed 0, 200 mV: the middle noise level of Figs 5.14 and 5.17),
around the force step."""

from __future__ import annotations

import numpy as np

from ..gallery.detection import NOISE_LEVELS, samples
from ..gallery.figure import Curve, FigureData, Panel
from ..lumped.noise import normals

FIGURE = "5.15"
TITLE = "Sensing signal (Table 5.3, F_ex = 60 N)"


def compute(fast: bool = False) -> FigureData:
    t, v, det, onset = samples()
    y = v + NOISE_LEVELS[1] * normals(0, 0, v.size)
    keep = t >= onset - 0.02
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time (ms)",
        [
            Curve("V_sens", t[keep], {"V_sens": v[keep]}),
            Curve("samples with noise", t[keep], {"V_sens": y[keep]}),
        ],
        [Panel("V_sens", "V_sens (V)", xscale=1e3)],
        {"V_sb_V": float(v[0]), "dip_after_5ms_V": float(v[0] - np.interp(onset + 5e-3, t, v))},
    )
