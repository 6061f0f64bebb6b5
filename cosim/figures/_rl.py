"""A coil whose static inductance is ``L`` with the armature held (for the RL figures)."""

from __future__ import annotations

from ..lumped import MU0

__all__ = ["rl_coil"]


def rl_coil(L: float, R: float, N: float = 500.0, l: float = 1e-4) -> dict:
    """``[coil]`` keys of an ``N``-turn coil with ``mu0 N^2 A_eq / l = L`` (H), ``R_c = R``."""
    return {"N": N, "l": l, "A_eq": L * l / (MU0 * N**2), "R_c": R, "m": 1.0}
