"""Eddy quantities of the thesis (eqs 5.36-5.45) from FEM time series.

Given the coil current ``i``, the FEM flux ``phi = psi / N`` (the thesis's
``phi_eddy``, the flux actually linked) and the opening ``x``:

    phi_fl     = mu0 N A_eq i / (l + x0 + x)                   5.36 with i_eddy = 0
    i'_eddy    = i - phi (l + x0 + x) / (mu0 N A_eq)           5.39
    x_eddy     = (l + x0 + x) (phi_fl - phi) / phi             5.43
    x'_eddy    = l' / (l + x0 + x) * x_eddy,  l' = l_nl / mu_r  5.37, 5.45

``l + x0 + x`` is the lumped model's reluctance length (DESIGN.md: ``R_m = (l + x0 +
x) / (mu0 A_eq)``). ``x_eddy`` lumps eddy currents and leakage: with the FEM's own
effective length differing from ``l`` it is not exactly 0 in steady state (the
steady value is the leakage/fringing part; see docs/fem.md).
"""

from __future__ import annotations

import numpy as np

from .materials import MU0

__all__ = ["eddy_quantities"]


def eddy_quantities(
    i, phi, x, N: float, A_eq: float, l: float, x0: float = 0.0, l_prime: float | None = None
) -> dict:
    """Thesis eddy variables (SI units) of a run.

    Parameters
    ----------
    i, phi, x : array_like
        Current (A), flux per turn ``psi / N`` (Wb), opening (m).
    N, A_eq, l, x0 : float
        Turns, equivalent area (m^2), core length (m), residual gap (m).
    l_prime : float, optional
        ``l' = l_nl / mu_r`` (m) of 5.37 for ``x'_eddy``; NaN when not given.

    Returns
    -------
    dict with ``phi_fl`` (Wb), ``i_eddy_aux`` (A), ``x_eddy`` (m), ``x_eddy_aux`` (m).
    ``x_eddy`` is 0 where ``phi = 0``.

    Examples
    --------
    >>> q = eddy_quantities([0.02], [0.5 * 1.2566e-6 * 870 * 0.0016 * 0.02 / 6.11e-5],
    ...                     [0.0], 870, 0.0016, 6.11e-5)
    >>> round(float(q["x_eddy"][0] / 6.11e-5), 3)     # half the ideal flux: x_eddy = l
    1.0
    """
    i, phi, x = (np.asarray(a, float) for a in (i, phi, x))
    length = l + x0 + x
    phi_fl = MU0 * N * A_eq * i / length
    i_aux = i - phi * length / (MU0 * N * A_eq)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_eddy = np.where(phi != 0, length * (phi_fl - phi) / np.where(phi != 0, phi, 1), 0.0)
    x_aux = (l_prime / length * x_eddy) if l_prime is not None else np.full_like(x_eddy, np.nan)
    return {"phi_fl": phi_fl, "i_eddy_aux": i_aux, "x_eddy": x_eddy, "x_eddy_aux": x_aux}
