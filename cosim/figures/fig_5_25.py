"""Fig 5.25: gap profiles of the Table 5.4 lock for several high voltages of direct
activation. The thesis lists neither the voltages nor, for this figure, the force; we
use 20, 30, 40 and 60 V on a 20 N step (Table 5.4's 80 N is not recovered by any of
them: docs/thesis-notes.md)."""

from __future__ import annotations

from ..gallery.activation import activation_figure

FIGURE = "5.25"
TITLE = "Gap for several activation voltages (Table 5.4, 20 N)"
VOLTAGES = (20.0, 30.0, 40.0, 60.0)
FORCE = 20.0


def compute(fast: bool = False):
    return activation_figure(
        FIGURE,
        TITLE,
        [(f"V_up = {V:g} V", f"V_up={V:g}", FORCE, "direct", {"V_up": V}) for V in VOLTAGES],
        fast,
    )
