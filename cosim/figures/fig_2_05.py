"""Fig 2.5: end-effector paths towards P_2 and speed profiles for damping set one of Table
2.2 under the modified Jacobian transpose controller (2.37), k w1 = 10 N/m, for the
line-spring weights of ``data/thesis/ch2_controller.toml`` (w2 = 0 is plain JT)."""

from .fig_2_03 import family

FIGURE = "2.5"
TITLE = "Paths towards P_2 and speed profiles, damping set one"

__all__ = ["FIGURE", "TITLE", "compute"]


def compute(fast: bool = False):
    return family(FIGURE, TITLE, "P_2", "c_set_one", fast)
