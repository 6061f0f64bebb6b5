"""A coil whose static inductance is ``L`` with the armature held (for the RL figures)."""

from __future__ import annotations

from ..lumped.constants import MU0

__all__ = ["rl_coil", "rl_curves"]


def rl_coil(L: float, R: float, N: float = 500.0, l: float = 1e-4) -> dict:
    """``[coil]`` keys of an ``N``-turn coil with ``mu0 N^2 A_eq / l = L`` (H), ``R_c = R``."""
    return {"N": N, "l": l, "A_eq": L * l / (MU0 * N**2), "R_c": R, "m": 1.0}


def rl_curves(figure: str, cases, fast: bool):
    """One switch-on curve ``i(t)`` of the RL circuit of Figs 5.18/5.21 (L = 1 H,
    R = 100 ohm, armature held) per case ``(legend, V, R')``."""
    from ..thesis_data import values
    from .lumped import run_curve

    s = values("settings_text")
    dt = 2e-4 if fast else 5e-5
    return [
        run_curve(
            f"Fig {figure}",
            label,
            {"i": "i"},
            run={"stop_time": 0.05, "output_interval": dt, "initial": "zero"},
            coil=rl_coil(s["L_rl"], s["R_rl"]),
            circuit={"V_sup": V, "Z_x": Rp, "activation": "none"},
        )[0]
        for label, V, Rp in cases
    ]
