"""Fig 2.4: end-effector paths towards P_1 and speed profiles for damping set two of Table
2.2 under the modified Jacobian transpose controller (2.37), k w1 = 10 N/m, for the
line-spring weights of ``data/thesis/ch2_controller.toml`` (w2 = 0 is plain JT)."""

from .fig_2_03 import family

FIGURE = "2.4"
TITLE = "Paths towards P_1 and speed profiles, damping set two"

__all__ = ["FIGURE", "TITLE", "compute"]


def compute(fast: bool = False):
    return family(FIGURE, TITLE, "P_1", "c_set_two", fast)
