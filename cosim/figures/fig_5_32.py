"""Fig 5.32: inductor-based activation (L_s = 0.1 H charged to i_2 = 0.5 A) for several
external forces (Table 5.4 lock), with the physical flux-linkage junction and, for
comparison, the thesis's energy junction (5.68). Forces (not listed): 10, 15, 20 N."""

from __future__ import annotations

from ..gallery.activation import activation_figure
from ..thesis_data import values

FIGURE = "5.32"
TITLE = "Inductor-based activation (Table 5.4, L_s = 0.1 H, i_2 = 0.5 A)"
FORCES = (10.0, 15.0, 20.0)


def compute(fast: bool = False):
    s = values("settings_text")
    return activation_figure(
        FIGURE,
        TITLE,
        [
            (
                f"F_ex = {F:g} N, {j} junction",
                f"{j} F_ex={F:g}",
                F,
                "inductor",
                {"L_s": s["L_s"], "i_2": s["i_2"], "junction": j},
            )
            for j in ("flux", "energy")
            for F in FORCES
        ],
        fast,
    )
