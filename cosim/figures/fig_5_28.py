"""Fig 5.28: capacitor-based activation for several capacitors (Table 5.4 lock, 25 N):
the 40 V supply in series with the capacitor (discharged in stand-by through R_high)
drives the coil until i_safe. Capacitors (not listed beyond 500 uF): 100, 250, 500 and
1000 uF."""

from __future__ import annotations

from ..gallery.activation import activation_figure
from ..thesis_data import values

FIGURE = "5.28"
TITLE = "Capacitor-based activation for several capacitors (Table 5.4, 25 N)"
CAPACITORS = (100e-6, 250e-6, 500e-6, 1000e-6)


def compute(fast: bool = False):
    F = values("settings_text")["F_ex_capacitor"]
    return activation_figure(
        FIGURE,
        TITLE,
        [(f"C = {C * 1e6:g} uF", f"C={C * 1e6:g}uF", F, "capacitor", {"C": C}) for C in CAPACITORS],
        fast,
    )
