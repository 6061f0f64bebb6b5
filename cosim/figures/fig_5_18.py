"""Fig 5.18: current of an RL circuit (R = 100 ohm, L = 1 H) for several supply voltages.
The time constant is the same; the time to reach a given current shrinks with the
voltage. The thesis does not list the voltages; we use 12, 24, 48 and 96 V and report
the time to 100 mA."""

from __future__ import annotations

from ..figure import FigureData, Panel
from ..thesis_data import values
from ._lumped import run_curve, time_to
from ._rl import rl_coil

FIGURE = "5.18"
TITLE = "RL current for several supply voltages (R = 100 ohm, L = 1 H)"
VOLTAGES = (12.0, 24.0, 48.0, 96.0)
LEVEL = 0.1   # A


def compute(fast: bool = False) -> FigureData:
    s = values("settings_text")
    dt = 2e-4 if fast else 5e-5
    curves, notes = [], {}
    for V in VOLTAGES:
        c, _ = run_curve("Fig 5.18", f"V = {V:g} V", {"i": "i"},
                         run={"stop_time": 0.05, "output_interval": dt, "initial": "zero"},
                         coil=rl_coil(s["L_rl"], s["R_rl"]),
                         circuit={"V_sup": V, "Z_x": 0.0, "activation": "none"})
        curves.append(c)
        notes[f"t_to_100mA_at_{V:g}V_s"] = time_to(c.x, c.y["i"], LEVEL)
    return FigureData(FIGURE, TITLE, "time", "time (ms)", curves,
                      [Panel("i", "i (mA)", scale=1e3, xscale=1e3)], notes)
