"""Fig 5.9: magnetic flux for different conductor structures (core and armature laminated
alike, as in Chapter 5) during the 16 N separation of Table 5.2 (FEM, armature moving):
the FEM flux ``phi_eddy = psi / N`` and the ideal flux ``phi_fl`` of eq. 5.36 with
``i_eddy = 0`` from the same current and position.
See ``cosim/gallery/fem.py`` for the case (the armature starts 100 um open)."""

from ..gallery import fem as _fem
from ..gallery.figure import FigureData, Panel

FIGURE = "5.9"
TITLE = "Magnetic flux for different conductor structures (FEM)"


def compute(fast: bool = False) -> FigureData:
    curves = _fem.curves(fast, {"phi_eddy": "phi", "phi_fl": "phi_fl"})
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time (ms)",
        curves,
        [
            Panel("phi_eddy", "phi_eddy, FEM (mWb)", scale=1e3, xscale=1e3),
            Panel("phi_fl", "phi_fl, ideal (mWb)", scale=1e3, xscale=1e3),
        ],
        _fem.notes(fast, ("flux_lag_s",)),
    )
