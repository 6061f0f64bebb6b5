"""Fig 5.7: sensing voltage for several inductances, set by the number of turns N
(Table 5.1 resistances, F_ex = 15 N). The stand-by attraction grows as N^2, so only
N <= 546 lets 15 N detach the armature; we use N = 400, 450, 500 and 540."""

from ..lumped.constants import MU0
from ..thesis_data import values
from ..gallery.sensing import sensing_figure

FIGURE = "5.7"
TITLE = "Sensing voltage for different inductances (F_ex = 15 N)"
TURNS = (400.0, 450.0, 500.0, 540.0)


def compute(fast: bool = False):
    v = values("table_5_1")
    cases = []
    for N in TURNS:
        L = MU0 * N**2 * v["A_eq"] / v["l"]
        cases.append((f"N = {N:g} (L = {L:.2f} H)", {"N": N}, {}, 15.0))
    return sensing_figure(FIGURE, TITLE, cases, fast)
