"""Fig 5.29: capacitor-based activation (C = 500 uF, 40 V) for several external forces
(Table 5.4 lock). Forces (not listed beyond 25 N): 10, 15, 20 and 25 N."""

from __future__ import annotations

from ..gallery.activation import activation_figure
from ..thesis_data import values

FIGURE = "5.29"
TITLE = "Capacitor-based activation for several forces (Table 5.4, 500 uF)"
FORCES = (10.0, 15.0, 20.0, 25.0)


def compute(fast: bool = False):
    C = values("settings_text")["C"]
    return activation_figure(
        FIGURE, TITLE, [(f"F_ex = {F:g} N", f"F_ex={F:g}", F, "capacitor", {"C": C}) for F in FORCES], fast
    )
