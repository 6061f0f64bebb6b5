"""Fig 5.18: current of an RL circuit (R = 100 ohm, L = 1 H) for several supply voltages.
The time constant is the same; the time to reach a given current shrinks with the
voltage. The thesis does not list the voltages; we use 12, 24, 48 and 96 V and report
the time to 100 mA."""

from __future__ import annotations

from ..gallery.figure import FigureData, Panel
from ..gallery.lumped import time_to
from ..gallery.rl import rl_curves

FIGURE = "5.18"
TITLE = "RL current for several supply voltages (R = 100 ohm, L = 1 H)"
VOLTAGES = (12.0, 24.0, 48.0, 96.0)
LEVEL = 0.1  # A


def compute(fast: bool = False) -> FigureData:
    curves = rl_curves(FIGURE, [(f"V = {V:g} V", V, 0.0) for V in VOLTAGES], fast)
    notes = {f"t_to_100mA_at_{V:g}V_s": time_to(c.x, c.y["i"], LEVEL) for V, c in zip(VOLTAGES, curves)}
    return FigureData(
        FIGURE, TITLE, "time", "time (ms)", curves, [Panel("i", "i (mA)", scale=1e3, xscale=1e3)], notes
    )
