"""Fig 5.13: the sensing voltage for different conductor structures (FEM, Table 5.2,
16 N separation from 100 um open), the lamination of the whole conductor (core and
armature) varied as in the thesis's Chapter 5. Notes: the largest drop of ``V_sens``
below stand-by per conductor, the drop 5 ms after the load (the initial gradient), the
solid/laminated ratio of the whole conductor and of the armature alone (laminated core,
Chapter 6), and the ratio table of :mod:`cosim.fem_lamination` (full: every start, both
variants, three meshes with the observed order; fast: the curated start only)."""

from ..gallery import fem as _fem
from ..gallery.figure import FigureData, Panel

FIGURE = "5.13"
TITLE = "Sensing voltage for different conductor structures (FEM)"


def compute(fast: bool = False) -> FigureData:
    curves = _fem.curves(fast, {"V_sens": "V_sens", "x": "x"})
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time (ms)",
        curves,
        [Panel("V_sens", "V_sens (V)", xscale=1e3), Panel("x", "x (mm)", scale=1e3, xscale=1e3)],
        _fem.notes(fast, ("dip_V", "t_dip_s", "dip_5ms_V", "E_eddy_J", "energy_rel_mismatch"))
        | _fem.ratio_notes(fast),
    )
