"""Fig 5.21: RL current with an external resistor R' (L = 1 H, R = 100 ohm, 12 V). The
time constant L/(R + R') shrinks but the initial slope V/L (5.64) does not, so adding
resistance does not speed up the current. R' values (not listed): 0, 100, 200, 400 ohm."""

from __future__ import annotations

import numpy as np

from ..gallery.figure import FigureData, Panel
from ..gallery.rl import rl_curves
from ..thesis_data import values

FIGURE = "5.21"
TITLE = "RL current with an external resistor (L = 1 H, R = 100 ohm, 12 V)"
RESISTORS = (0.0, 100.0, 200.0, 400.0)


def compute(fast: bool = False) -> FigureData:
    s = values("settings_text")
    curves = rl_curves(FIGURE, [(f"R' = {Rp:g} ohm", s["V_sup_rl"], Rp) for Rp in RESISTORS], fast)
    notes = {}
    for Rp, c in zip(RESISTORS, curves):
        notes[f"slope over the first output interval at R'={Rp:g}_A_per_s"] = float(
            np.diff(c.y["i"][:2])[0] / np.diff(c.x[:2])[0]
        )
        notes[f"tau at R'={Rp:g}_s"] = s["L_rl"] / (s["R_rl"] + Rp)
    return FigureData(
        FIGURE, TITLE, "time", "time (ms)", curves, [Panel("i", "i (mA)", scale=1e3, xscale=1e3)], notes
    )
