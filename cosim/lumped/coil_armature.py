"""Eddy cells on the armature's flux, leakage apart (``coil.cell_flux = "armature"``).

docs/lumped-model.md, "Table coil", "Cells on the armature's flux". The table carries the
coil's total linkage ``psi(x, i)`` and the linkage of the armature's flux
``psi_a(x, i)`` (column ``psi_a``, :attr:`~cosim.lumped.coil_table.TableLaw.arm`); the
leakage linkage is their difference, ``psi_l = psi - psi_a``, taken between the two
interpolants (the Fritsch-Carlson slopes along ``i`` are not linear in the data, so an
interpolant of its own for ``psi_l`` would not add up to the ``psi`` of the table law).
The states are the total linkage ``psi = N phi``, the cell fluxes ``phi_k`` and ``x``;
the current ``i``, the armature's flux ``phi_a`` and its static current ``i_a`` solve

    N phi_a  = psi_a(x, i_a)
    N i      = N i_a + sum_k theta_k,        theta_k = R_e[k] (phi_a - phi_k)
    psi      = psi_l(x, i) + N phi_a

by a scalar root in ``i_a`` (``phi_a`` increases with it: the same root as one in
``phi_a``): ``g(i_a) = psi_l(x, i) + psi_a(x, i_a) - psi`` increases while the
differential leakage inductance is >= 0, solved by Newton safeguarded by bisection. The
cells follow the armature's flux, ``G_e[k] dphi_k/dt = theta_k``. From the co-energies
``W'_a = int psi_a di``, ``W'_l = int psi_l di``:

    f_m   = -dW'_l/dx (x, i) - dW'_a/dx (x, i_a)
    W_mag = [i psi_l - W'_l(x, i)] + [i_a N phi_a - W'_a(x, i_a)] + sum_k theta_k^2 / (2 R_e[k])

so that ``i dpsi/dt = dW_mag/dt + sum_k theta_k^2 / G_e[k] + f_m dx/dt`` exactly. With
``psi_a = psi`` this is the law with the cells on the coil's flux; without cells, the
table law alone.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np

from .coil_table import TableLaw

__all__ = ["ArmatureState", "solve", "force", "energy", "gradient", "relaxed_flux"]


@dataclass(frozen=True)
class ArmatureState:
    """The algebraic state of the coil at ``(psi, phi_k, x)``.

    Attributes
    ----------
    i : float
        Coil current, A.
    i_a : float
        Static current of the armature's flux alone, ``psi_a(x, i_a) = N phi_a``, A.
    phi_a : float
        Flux through the armature, Wb.
    """

    i: float
    i_a: float
    phi_a: float


def _arm(law: TableLaw) -> TableLaw:
    if law.arm is None:
        raise ValueError("coil.cell_flux = 'armature' needs a table with the psi_a column")
    return law.arm


def _hermite(I: list, P: list, D: list, i: float) -> tuple[float, float]:
    """``(psi, dpsi/di)`` at current ``i`` (A) of the odd monotone cubic with node values
    ``P`` and slopes ``D`` on the currents ``I`` (linear beyond the last), as
    :meth:`~cosim.lumped.coil_table.TableLaw.rows` row by row."""
    a = abs(i)
    if a >= I[-1]:
        p, d = P[-1] + D[-1] * (a - I[-1]), D[-1]
    else:
        k = min(bisect.bisect_right(I, a) - 1, len(I) - 2)
        h = I[k + 1] - I[k]
        t = (a - I[k]) / h
        t2, t3 = t * t, t * t * t
        p0, p1, d0, d1 = P[k], P[k + 1], h * D[k], h * D[k + 1]
        p = (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + t) * d0 + (-2 * t3 + 3 * t2) * p1 + (t3 - t2) * d1
        d = (
            (6 * t2 - 6 * t) * p0 + (3 * t2 - 4 * t + 1) * d0 + (-6 * t2 + 6 * t) * p1 + (3 * t2 - 2 * t) * d1
        ) / h
    return (math.copysign(p, i) if i else 0.0), d


def solve(law: TableLaw, N: float, R_e: np.ndarray, psi: float, phik: np.ndarray, x: float) -> ArmatureState:
    """Current and armature flux at total linkage ``psi`` (Wb), cell fluxes ``phik`` (Wb)
    and opening ``x`` (m).

    Parameters
    ----------
    law : TableLaw
        The table law with its armature law :attr:`~cosim.lumped.coil_table.TableLaw.arm`.
    N : float
        Turns.
    R_e : ndarray
        Cell reluctances, A/Wb.
    psi : float
        Total flux linkage, Wb.
    phik : ndarray
        Cell fluxes, Wb.
    x : float
        Gap, m.

    Returns
    -------
    ArmatureState
    """
    arm = _arm(law)
    c, _ = law.weights(x)
    S, b = float(np.sum(R_e)), float(np.sum(R_e * phik))
    # both laws along i at this opening (the spline is linear in the rows): the armature's
    # and the leakage's (the difference of the two) node values and slopes
    I = law.i.tolist()
    Pa, Da = (c @ arm.p).tolist(), (c @ arm.d).tolist()
    Pl, Dl = (c @ law.p - c @ arm.p).tolist(), (c @ law.d - c @ arm.d).tolist()

    def g(ia: float) -> tuple[float, float, float, float]:
        pa, da = _hermite(I, Pa, Da, ia)
        i = ia + (S * pa / N - b) / N
        pl, dl = _hermite(I, Pl, Dl, i)
        return pl + pa - psi, dl * (1.0 + S * da / N**2) + da, i, pa

    ia = law.current(x, psi)  # the root without cells
    lo, hi, step = -math.inf, math.inf, max(abs(ia), 1e-6)
    for _ in range(200):
        val, dval, _, _ = g(ia)
        if val == 0.0:
            break
        if val > 0:
            hi = ia
        else:
            lo = ia
        new = ia - val / dval if dval > 0 else math.nan
        if not lo < new < hi:  # bisect the bracket, or widen it
            if math.isfinite(lo) and math.isfinite(hi):
                new = 0.5 * (lo + hi)
            else:
                new, step = (ia - step if val > 0 else ia + step), 2.0 * step
        done = abs(new - ia) <= 2e-16 * abs(ia) or hi - lo <= 4e-16 * abs(ia)
        ia = new
        if done:
            break
    _, _, i, pa = g(ia)
    return ArmatureState(i, ia, pa / N)


def relaxed_flux(law: TableLaw, N: float, psi: float, x: float) -> float:
    """Armature flux ``phi_a`` (Wb) with the cells relaxed (``theta_k = 0``: the DC state,
    ``i_a = i = i(psi, x)`` of the table law) at linkage ``psi`` (Wb), gap ``x`` (m).

    Parameters
    ----------
    law : TableLaw
        The table law with its armature law.
    N : float
        Turns.
    psi : float
        Total flux linkage, Wb.
    x : float
        Gap, m.
    """
    return _arm(law).psi(x, law.current(x, psi)) / N


def force(law: TableLaw, st: ArmatureState, x: float) -> float:
    """Attraction ``-dW'_l/dx (x, i) - dW'_a/dx (x, i_a)``, N (> 0 pulls the armature in).

    Parameters
    ----------
    law : TableLaw
        The table law with its armature law.
    st : ArmatureState
        The state at ``x`` (:func:`solve`).
    x : float
        Gap, m.
    """
    arm = _arm(law)
    _, dc = law.weights(x)
    w = law.rows(st.i)[2] - arm.rows(st.i)[2] + arm.rows(st.i_a)[2]
    return -float(dc @ w) / (x + law.x_ref)


def energy(law: TableLaw, N: float, R_e: np.ndarray, st: ArmatureState, phik: np.ndarray, x: float) -> float:
    """Stored magnetic energy ``W_mag`` (J): the leakage's, the armature's and the cells'.

    Parameters
    ----------
    law : TableLaw
        The table law with its armature law.
    N : float
        Turns.
    R_e : ndarray
        Cell reluctances, A/Wb.
    st : ArmatureState
        The state at ``x`` (:func:`solve`).
    phik : ndarray
        Cell fluxes, Wb.
    x : float
        Gap, m.
    """
    arm = _arm(law)
    c, _ = law.weights(x)
    (p_t, _, w_t), (p_a, _, w_at) = law.rows(st.i), arm.rows(st.i)
    psi_l = math.copysign(float(c @ (p_t - p_a)), st.i) if st.i else 0.0
    w_l = float(c @ (w_t - w_at))
    w_a = float(c @ arm.rows(st.i_a)[2])
    cells = 0.5 * float(np.sum(R_e * (st.phi_a - phik) ** 2))
    return st.i * psi_l - w_l + st.i_a * N * st.phi_a - w_a + cells


def gradient(
    law: TableLaw, N: float, R_e: np.ndarray, st: ArmatureState, x: float
) -> tuple[float, np.ndarray, float]:
    """Partial derivatives of the current ``i(psi/N, phi_k, x)``: ``(di/dphi, di/dphi_k,
    di/dx)`` (A/Wb, A/Wb per cell, A/m), from the implicit equations of :func:`solve`.

    Parameters
    ----------
    law : TableLaw
        The table law with its armature law.
    N : float
        Turns.
    R_e : ndarray
        Cell reluctances, A/Wb.
    st : ArmatureState
        The state at ``x`` (:func:`solve`).
    x : float
        Gap, m.
    """
    arm = _arm(law)
    A, A_x = arm.derivatives(x, st.i_a)
    t_i, t_x = law.derivatives(x, st.i)
    a_i, a_x = arm.derivatives(x, st.i)
    L_i, L_x = t_i - a_i, t_x - a_x  # of the leakage, at i
    S = float(np.sum(R_e))
    Q = N / A + S / N  # di/dphi without leakage
    den = N + Q * L_i
    return Q * N / den, -np.asarray(R_e, float) / den, (-Q * (L_x + A_x) + S * A_x / N) / den
