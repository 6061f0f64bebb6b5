"""A physics estimate of the eddy cells of a solid armature (to be replaced by the FEM
calibration): the first Foster terms of a conducting steel slab's magnetic impedance.

Flux travels along the armature plate (thickness ``d``) from the centre pole to the
outer poles, with the same tangential field on both faces. One-dimensional diffusion
in the slab gives its reluctance at the complex frequency ``s`` (e.g. Stoll, *The
analysis of eddy currents*, 1974, ch. 2; the lamination problem):

    R(s) = R_a * u coth(u),   u = (d/2) sqrt(s mu sigma),   mu = mu0 mu_r

with ``R_a`` the plate's DC reluctance. The partial fractions of ``u coth u``,

    u coth u = 1 + sum_{n>=1} 2 u^2 / (u^2 + n^2 pi^2),   u^2 = s tau_d,  tau_d = mu sigma d^2 / 4,

are Foster eddy cells of docs/lumped-model.md (cell MMF ``R_e s/(s + 1/tau) phi``):

    R_e[n] = 2 R_a,   tau_n = tau_d / (n pi)^2,   G_e[n] = R_e[n] tau_n.

The constant term ``R_a`` is part of the lumped core length ``l`` already. Truncating
after ``n_cells`` terms drops the dynamics faster than ``tau_{n_cells}``.

Inputs (all stated, none fitted): AISI 1018 low-carbon steel, resistivity
1.59e-7 ohm m at 20 C (ASM/MatWeb data sheet value, sigma = 6.29e6 S/m); relative
permeability 1000 (low-carbon steel well below saturation: a few hundred to a few
thousand); the armature of a 1200 lbf EM lock, 185 mm x 61 mm x 12.7 mm (1/2 in
thick; our assumption, the thesis gives no dimensions), three poles along its length,
so the flux crosses from the centre pole to each outer pole over half the pole pitch
``w/3`` through the section ``d x L`` in two parallel halves.
"""

from __future__ import annotations

import cmath
import math

from .constants import MU0

__all__ = ["slab_cells", "STEEL", "ARMATURE", "slab_reluctance_ratio", "main"]

STEEL = {"resistivity": 1.59e-7, "mu_r": 1000.0}  # ohm m, -
ARMATURE = {"thickness": 0.0127, "width": 0.061, "length": 0.185}  # m


def slab_cells(n_cells: int = 6, steel=STEEL, armature=ARMATURE) -> dict:
    """Foster cells ``R_e`` (A/Wb), ``G_e`` (S) and the inputs they come from.

    Parameters
    ----------
    n_cells : int
        Number of Foster terms.
    steel : dict
        ``resistivity`` (ohm m) and ``mu_r`` (-) of the armature's steel.
    armature : dict
        ``thickness``, ``width`` and ``length`` of the armature, m.

    Examples
    --------
    >>> c = slab_cells(2)
    >>> round(c["tau"][0] / c["tau"][1], 6)          # tau_n ~ 1/n^2
    4.0
    """
    d, w, L = armature["thickness"], armature["width"], armature["length"]
    sigma, mu = 1.0 / steel["resistivity"], MU0 * steel["mu_r"]
    l_half = w / 3.0  # centre pole to an outer pole
    R_a = (l_half / (mu * d * L)) / 2.0  # two halves in parallel
    tau_d = mu * sigma * d**2 / 4.0
    taus = [tau_d / (n * math.pi) ** 2 for n in range(1, n_cells + 1)]
    R_e = [2.0 * R_a] * n_cells
    return {"R_a": R_a, "tau_d": tau_d, "tau": taus, "R_e": R_e, "G_e": [r * t for r, t in zip(R_e, taus)]}


def slab_reluctance_ratio(
    s: complex, n_cells: int, steel=STEEL, armature=ARMATURE
) -> tuple[complex, complex]:
    """``R(s)/R_a`` exactly (``u coth u``) and from ``n_cells`` Foster terms.

    Parameters
    ----------
    s : complex
        Laplace variable, 1/s.
    n_cells : int
        Number of Foster terms.
    steel : dict
        ``resistivity`` (ohm m) and ``mu_r`` (-) of the armature's steel.
    armature : dict
        ``thickness``, ``width`` and ``length`` of the armature, m.
    """
    c = slab_cells(n_cells, steel, armature)
    u = cmath.sqrt(s * c["tau_d"])
    exact = u / cmath.tanh(u)
    fos = 1.0 + sum(2.0 * s / (s + 1.0 / t) for t in c["tau"])
    return exact, fos


def main() -> str:
    """The calibration file text (``python -m cosim.lumped.eddy_estimate``)."""
    c = slab_cells()
    fmt = lambda xs: "[" + ", ".join(f"{x:.6g}" for x in xs) + "]"  # noqa: E731
    size = " x ".join(f"{ARMATURE[k] * 1e3:g}" for k in ("length", "width", "thickness"))
    return f"""# Solid armature: PHYSICS ESTIMATE, to be replaced by the FEM calibration (cosim/calibrate).
# Written by `python -m cosim.lumped.eddy_estimate` (see its docstring for the derivation):
# first {len(c["R_e"])} Foster terms of a steel slab's reluctance R_a u coth(u),
# AISI 1018 (rho = {STEEL["resistivity"]:g} ohm m, mu_r = {STEEL["mu_r"]:g}),
# armature {size} mm (assumed).
# R_a = {c["R_a"]:.6g} A/Wb, tau_d = mu sigma d^2/4 = {c["tau_d"]:.6g} s, tau_n = tau_d/(n pi)^2.
source = "physics estimate: 1-D diffusion in a solid steel armature (cosim/lumped/eddy_estimate.py)"
estimate = true

[eddy]
R_e = {fmt(c["R_e"])}
G_e = {fmt(c["G_e"])}
"""


if __name__ == "__main__":  # pragma: no cover
    print(main(), end="")
