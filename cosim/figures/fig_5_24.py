"""Fig 5.24: typical response of the Table 5.4 lock with high-voltage (40 V) direct
activation: force, gap, current, sensing voltage and switching mode, for a 20 N step
(held) and for Table 5.4's 80 N (not held: docs/thesis-notes.md)."""

from __future__ import annotations

from ..gallery.activation import activation_figure
from ..gallery.figure import FigureData, Panel
from ..thesis_data import values

FIGURE = "5.24"
TITLE = "Response with high-voltage activation (Table 5.4, 40 V)"
FORCES = (20.0, 80.0)


def compute(fast: bool = False) -> FigureData:
    V_up = values("table_5_4")["V_up"]
    panels = [
        Panel("F_ex", "F_ex (N)", xscale=1e3),
        Panel("x", "x (mm)", scale=1e3, xscale=1e3),
        Panel("i", "i (mA)", scale=1e3, xscale=1e3),
        Panel("V_sens", "V_sens (V)", xscale=1e3),
        Panel("mode", "mode", xscale=1e3),
    ]
    return activation_figure(
        FIGURE,
        TITLE,
        [(f"F_ex = {F:g} N, V_up = {V_up:g} V", f"F_ex={F:g}", F, "direct", {"V_up": V_up}) for F in FORCES],
        fast,
        panels,
    )
