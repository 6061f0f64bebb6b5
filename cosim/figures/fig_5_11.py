"""Fig 5.11: (a) armature position and (b) auxiliary eddy displacement ``x'_eddy``
(eq. 5.45) for different conductor structures (core and armature alike) (FEM, 16 N
separation). ``x_eddy`` (eq. 5.43) is written beside it. Negative values: the eddy
currents hold the flux up, so the coil sees a smaller opening than the real one (Fig 5.12)."""

from ..gallery import fem as _fem
from ..gallery.figure import FigureData, Panel

FIGURE = "5.11"
TITLE = "Armature position and auxiliary eddy displacement (FEM)"


def compute(fast: bool = False) -> FigureData:
    curves = _fem.curves(fast, {"x": "x", "x_eddy_aux": "x_eddy_aux", "x_eddy": "x_eddy"})
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time (ms)",
        curves,
        [
            Panel("x", "x (mm)", scale=1e3, xscale=1e3),
            Panel("x_eddy_aux", "x'_eddy (um)", scale=1e6, xscale=1e3),
        ],
        _fem.notes(fast, ("x_eddy_at_dip_m", "x_eddy_eddy_part_m", "x_eddy_aux_at_dip_m")),
    )
