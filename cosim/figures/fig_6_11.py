"""Fig 6.11: force on the lock during the UL 1034 impact for several impact energies
(the thesis's figure is a schematic; ours is the ram-buffer model of ``cosim.lumped.loads``:
the 45.4 kg ram on 1.8 m cables, the Hertz buffer derived from 1400 N at 35 in).
Pull-backs 25, 30, 35 and 39 in: a higher energy raises the peak and shortens the pulse."""

from __future__ import annotations

import numpy as np

from ..gallery.figure import Curve, FigureData, Panel
from ..lumped.loads import UL_TRANSFER, ram_impact
from ..thesis_data import values

FIGURE = "6.11"
TITLE = "Impact force on the lock for several impact energies (UL 1034 ram)"
PULLBACKS_IN = (25.0, 30.0, 35.0, 39.0)


def compute(fast: bool = False) -> FigureData:
    s = values("settings_text")
    curves, notes = [], {}
    for d_in in PULLBACKS_IN:
        imp = ram_impact(d_in * 0.0254, s["ram_mass"], s["cable_length"], samples=201 if fast else 2001)
        F = UL_TRANSFER * imp.F_b
        curves.append(Curve(f"{d_in:g} in ({imp.energy:.0f} J)", imp.t, {"F_ex": F}))
        notes[f"{d_in:g} in: energy_J, peak_N, duration_s"] = [imp.energy, float(np.max(F)), imp.t_end]
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time from first contact (ms)",
        curves,
        [Panel("F_ex", "force on the lock (N)", xscale=1e3)],
        notes,
    )
