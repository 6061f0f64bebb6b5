"""Fig 5.17: detection delay against the window size M, threshold h = 50 (Table 5.3 case;
three noise levels, mean over seeds). M = 1 is a plain threshold check on the last sample."""

from __future__ import annotations

import numpy as np

from ..gallery.detection import NOISE_LEVELS, delays
from ..gallery.figure import Curve, FigureData, Panel

FIGURE = "5.17"
TITLE = "Detection time against window size (h = 50, Table 5.3)"
H = 50.0


def compute(fast: bool = False) -> FigureData:
    Ms = np.array([1, 5, 10, 20, 30, 40] if fast else list(range(1, 41)))
    seeds = range(4 if fast else 40)
    curves, notes = [], {}
    for s in NOISE_LEVELS:
        rows = np.array([delays(H, int(M), seeds, s) for M in Ms])
        curves.append(
            Curve(
                f"noise {s * 1e3:g} mV",
                Ms.astype(float),
                {"delay": rows[:, 0], "delay_after_onset": rows[:, 1], "false_alarms": rows[:, 2]},
            )
        )
        ok = np.isfinite(rows[:, 1])
        notes[f"noise {s * 1e3:g} mV: linear fit slope of delay after onset (s per sample)"] = (
            float(np.polyfit(Ms[ok], rows[ok, 1], 1)[0]) if ok.sum() > 1 else None
        )
    return FigureData(
        FIGURE,
        TITLE,
        "M",
        "window size M",
        curves,
        [
            Panel("delay", "delay after (5.58) estimate (ms)", scale=1e3),
            Panel("delay_after_onset", "delay after the step (ms)", scale=1e3),
            Panel("false_alarms", "false-alarm fraction"),
        ],
        notes,
    )
