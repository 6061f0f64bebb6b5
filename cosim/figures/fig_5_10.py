"""Fig 5.10: the auxiliary eddy current ``i'_eddy`` (eq. 5.39) for different conductor
structures (core and armature laminated alike) during the 16 N separation (FEM, armature
moving). The laminated armature's ``i'_eddy`` is the leakage part of the lumped model
(no eddy currents in it)."""

from ..gallery import fem as _fem
from ..gallery.figure import FigureData, Panel

FIGURE = "5.10"
TITLE = "Equivalent auxiliary eddy current for different conductor structures (FEM)"


def compute(fast: bool = False) -> FigureData:
    curves = _fem.curves(fast, {"i_eddy_aux": "i_eddy_aux"})
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time (ms)",
        curves,
        [Panel("i_eddy_aux", "i'_eddy (mA)", scale=1e3, xscale=1e3)],
        _fem.notes(fast, ("i_eddy_aux_max_A",)),
    )
