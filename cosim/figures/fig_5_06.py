"""Fig 5.6: sensing voltage for several external forces (Table 5.1 coil; the stand-by
attraction is 12.6 N, so every force shown detaches the armature). The thesis does not
list the forces; we use 15, 20, 30 and 50 N."""

from ..gallery.sensing import sensing_figure

FIGURE = "5.6"
TITLE = "Sensing voltage for different external forces (Table 5.1)"
FORCES = (15.0, 20.0, 30.0, 50.0)


def compute(fast: bool = False):
    return sensing_figure(FIGURE, TITLE, [(f"F_ex = {F:g} N", {}, {}, F) for F in FORCES], fast)
