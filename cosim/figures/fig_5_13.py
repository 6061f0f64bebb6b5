"""Fig 5.13: the sensing voltage for different armature structures (FEM, Table 5.2,
16 N separation). Notes: the largest drop of ``V_sens`` below stand-by per armature,
the drop 5 ms after the load (the initial gradient) and the solid/laminated ratio."""

from ..gallery.figure import FigureData, Panel
from ..gallery import fem as _fem

FIGURE = "5.13"
TITLE = "Sensing voltage for different conductor structures (FEM)"


def compute(fast: bool = False) -> FigureData:
    curves = _fem.curves(fast, {"V_sens": "V_sens", "x": "x"})
    return FigureData(FIGURE, TITLE, "time", "time (ms)", curves,
                      [Panel("V_sens", "V_sens (V)", xscale=1e3),
                       Panel("x", "x (mm)", scale=1e3, xscale=1e3)],
                      _fem.notes(fast, ("dip_V", "t_dip_s", "dip_5ms_V", "E_eddy_J",
                                        "energy_rel_mismatch")))
