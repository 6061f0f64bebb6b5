"""Fig 5.12: the equivalent movement ``x + x_eddy`` the coil sees, against the real
position ``x`` (FEM, 16 N separation, three conductor structures, core and armature alike)."""

from ..gallery import fem as _fem
from ..gallery.figure import FigureData, Panel

FIGURE = "5.12"
TITLE = "Equivalent movement of the armature (FEM)"


def compute(fast: bool = False) -> FigureData:
    curves = _fem.curves(fast, {"x_seen": lambda T: T["x"] + T["x_eddy"], "x": "x"})
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time (ms)",
        curves,
        [
            Panel("x_seen", "x + x_eddy (mm)", scale=1e3, xscale=1e3),
            Panel("x", "x (mm)", scale=1e3, xscale=1e3),
        ],
        _fem.notes(fast, ("x_eddy_at_dip_m", "x_eddy_eddy_part_m")),
    )
