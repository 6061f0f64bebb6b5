"""Fig 5.8: sensing voltage for several stand-by currents, set by Z_x (Table 5.1 coil).
The thesis does not give the force or the resistances; we use F_ex = 30 N and
Z_x = 400, 500, 700 and 1000 ohm (24, 20, 15 and 11 mA)."""

from ..gallery.sensing import sensing_figure
from ..thesis_data import values

FIGURE = "5.8"
TITLE = "Sensing voltage for different stand-by currents (F_ex = 30 N)"
RESISTANCES = (400.0, 500.0, 700.0, 1000.0)


def compute(fast: bool = False):
    v = values("table_5_1")
    cases = [
        (f"Z_x = {Z:g} ohm (i_sb = {1e3 * v['V_sup'] / (v['R_c'] + Z):.1f} mA)", {}, {"Z_x": Z}, 30.0)
        for Z in RESISTANCES
    ]
    return sensing_figure(FIGURE, TITLE, cases, fast)
