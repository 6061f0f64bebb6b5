"""Fig 5.14: detection delay against the logarithm of the GLR threshold h, window M = 20
(Table 5.3 case; three noise levels, mean over seeds). See ``_detection`` for how the
delay is measured and why three noise levels."""

from __future__ import annotations

import numpy as np

from ..gallery.detection import NOISE_LEVELS, delays
from ..gallery.figure import Curve, FigureData, Panel

FIGURE = "5.14"
TITLE = "Detection time against threshold (M = 20, Table 5.3)"
M = 20


def compute(fast: bool = False) -> FigureData:
    log_h = np.linspace(2.0, 7.0, 6 if fast else 21)
    seeds = range(4 if fast else 40)
    curves, notes = [], {}
    for s in NOISE_LEVELS:
        rows = np.array([delays(float(np.exp(lh)), M, seeds, s) for lh in log_h])
        curves.append(
            Curve(
                f"noise {s * 1e3:g} mV",
                log_h,
                {"delay": rows[:, 0], "delay_after_onset": rows[:, 1], "false_alarms": rows[:, 2]},
            )
        )
        notes[f"noise {s * 1e3:g} mV: delay at ln h = 2, 7 (s)"] = [float(rows[0, 0]), float(rows[-1, 0])]
        notes[f"noise {s * 1e3:g} mV: false-alarm fraction at ln h = 2"] = float(rows[0, 2])
    return FigureData(
        FIGURE,
        TITLE,
        "ln_h",
        "ln(h)",
        curves,
        [
            Panel("delay", "delay after (5.58) estimate (ms)", scale=1e3),
            Panel("delay_after_onset", "delay after the step (ms)", scale=1e3),
            Panel("false_alarms", "false-alarm fraction"),
        ],
        notes,
    )
