"""Fig 5.26: gap profiles of the Table 5.4 lock with 40 V direct activation for several
external forces. The thesis does not list them; we use 10, 15, 20 and 30 N."""

from __future__ import annotations

from ..gallery.activation import activation_figure
from ..thesis_data import values

FIGURE = "5.26"
TITLE = "Gap for several external forces (Table 5.4, 40 V)"
FORCES = (10.0, 15.0, 20.0, 30.0)


def compute(fast: bool = False):
    V_up = values("table_5_4")["V_up"]
    return activation_figure(
        FIGURE, TITLE, [(f"F_ex = {F:g} N", f"F_ex={F:g}", F, "direct", {"V_up": V_up}) for F in FORCES], fast
    )
