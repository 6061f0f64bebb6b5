"""The table coil law: the coil's static magnetic state from a flux-linkage table psi(x, i).

One energy function carries everything (docs/lumped-model.md, "Table coil"): the
co-energy ``W'(x, i) = int_0^i psi(x, i') di'`` of an interpolant of the FEM's table
(``selfsense fem tables``), so the flux linkage ``psi = dW'/di``, the attraction
``f_m = -dW'/dx`` (at fixed ``i``) and the energy ``W = psi i - W'`` are consistent to
rounding, and the energy books of a simulation close.

Interpolant (the same formulas in C, ``fmus/models/coil/``):

* along ``i`` at each tabulated opening ``x_j``: a monotone piecewise cubic Hermite
  (Fritsch-Carlson slopes, as scipy's ``PchipInterpolator``), integrated exactly for
  ``W'``; beyond the last current, continued linearly with the last slope; odd in ``i``;
* along ``u = ln(x + x_ref)`` (the table crowds its openings near contact): a
  not-a-knot cubic spline through the row values (scipy's ``CubicSpline`` default),
  continued linearly with the end slope beyond both ends. The spline is linear in its
  data, so ``psi = dW'/di`` holds exactly; ``W'`` is C2 in ``u`` inside the table (hence
  ``f_m`` C1 in ``x``) and C1 across its ends.

The current of a flux linkage, ``i(psi, x)``, inverts the monotone cubic at fixed ``x``
(Newton safeguarded by bisection, to 1e-15 relative).

A table with the column ``psi_a`` (the coil's linkage of the armature's flux) carries a
second law of the same kind on the same grid, :attr:`TableLaw.arm`, for the eddy cells
on the armature's flux (``coil.cell_flux = "armature"``, :mod:`cosim.lumped.coil_armature`).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = ["TableLaw", "LEAKAGE_FLOOR", "pchip_slopes", "spline_operator", "load_table_law"]


def pchip_slopes(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Fritsch-Carlson slopes of a monotone cubic through ``(t, y)`` along the last axis.

    The same rule as scipy's ``PchipInterpolator``: weighted harmonic mean of the
    neighbouring secants inside (0 where they differ in sign), a one-sided three-point
    formula at the ends limited to keep the shape.

    Parameters
    ----------
    t : ndarray, shape (K,)
        Abscissae, strictly increasing, K >= 2.
    y : ndarray, shape (..., K)
        Ordinates.
    """
    h = np.diff(t)
    m = np.diff(y, axis=-1) / h
    d = np.zeros_like(y, dtype=float)
    if t.size == 2:
        d[..., 0] = d[..., 1] = m[..., 0]
        return d
    w1, w2 = 2 * h[1:] + h[:-1], h[1:] + 2 * h[:-1]
    a, b = m[..., :-1], m[..., 1:]
    same = (a * b) > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        hm = (w1 + w2) / (w1 / np.where(same, a, 1.0) + w2 / np.where(same, b, 1.0))
    d[..., 1:-1] = np.where(same, hm, 0.0)

    def end(h0, h1, m0, m1):
        e = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
        e = np.where(np.sign(e) != np.sign(m0), 0.0, e)
        return np.where((np.sign(m0) != np.sign(m1)) & (np.abs(e) > np.abs(3 * m0)), 3 * m0, e)

    d[..., 0] = end(h[0], h[1], m[..., 0], m[..., 1])
    d[..., -1] = end(h[-1], h[-2], m[..., -1], m[..., -2])
    return d


def spline_operator(u: np.ndarray) -> np.ndarray:
    """Matrix ``S`` with ``M = S y``: the second derivatives at the knots of the
    not-a-knot cubic spline through ``(u, y)`` (a parabola through 3 points, a line
    through 2).

    Parameters
    ----------
    u : ndarray, shape (J,)
        Knots, strictly increasing.
    """
    J = u.size
    if J < 3:
        return np.zeros((J, J))
    h = np.diff(u)
    A = np.zeros((J, J))
    R = np.zeros((J, J))
    for r in range(1, J - 1):
        A[r, r - 1], A[r, r], A[r, r + 1] = h[r - 1] / 6, (h[r - 1] + h[r]) / 3, h[r] / 6
        R[r, r - 1], R[r, r], R[r, r + 1] = 1 / h[r - 1], -1 / h[r - 1] - 1 / h[r], 1 / h[r]
    if J == 3:  # one cubic = the parabola: equal second derivatives
        A[0, 0], A[0, 1] = 1.0, -1.0
        A[-1, -1], A[-1, -2] = 1.0, -1.0
    else:  # third derivative continuous across the second and last-but-one knots
        A[0, 0], A[0, 1], A[0, 2] = -1 / h[0], 1 / h[0] + 1 / h[1], -1 / h[1]
        A[-1, -1], A[-1, -2], A[-1, -3] = -1 / h[-1], 1 / h[-1] + 1 / h[-2], -1 / h[-2]
    return np.linalg.solve(A, R)


#: The most negative leakage share ``(psi - psi_a) / psi`` a table may hold for the cells
#: on the armature's flux (-): the shipped B-H table reaches -0.086 % (contact, 1.83 A: the
#: mid-line cut's linkage against the coil's at saturation), the linear one 0; beyond 1 %
#: the armature would link more than the coil (a wrong ``psi`` or ``psi_a`` column). The
#: coil FMU refuses the same tables.
LEAKAGE_FLOOR = 0.01


class TableLaw:
    """Static magnetic law of the coil from ``psi`` on the grid ``x`` x ``i``.

    Parameters
    ----------
    x : array_like, shape (J,)
        Openings (m), strictly increasing, ``x[0] = 0`` (contact).
    i : array_like, shape (K,)
        Currents (A), strictly increasing, ``i[0] = 0``.
    psi : array_like, shape (J, K)
        Flux linkage (Wb); ``psi[:, 0] = 0``, increasing along ``i``.
    x_ref : float
        Offset of the spline coordinate ``u = ln(x + x_ref)`` (m), > 0 (the table's
        residual gap ``x0``).
    psi_a : array_like, shape (J, K), optional
        The coil's linkage of the armature's flux (Wb), ``psi_a[:, 0] = 0``, increasing
        along ``i``: kept as :attr:`arm`, a law of its own on the same grid (``None``
        without the column).

    Examples
    --------
    A linear law ``psi = L(x) i`` is reproduced exactly at the nodes:

    >>> x, i = np.array([0.0, 1e-4, 1e-3]), np.array([0.0, 0.1, 0.2])
    >>> L = 20.0 / (1 + x / 6e-5)
    >>> law = TableLaw(x, i, np.outer(L, i), 1.26e-5)
    >>> bool(abs(law.psi(1e-4, 0.1) / 0.1 - L[1]) < 1e-12 * L[1])
    True
    """

    def __init__(self, x, i, psi, x_ref: float, psi_a=None):
        x, cur, psi = (np.asarray(a, float) for a in (x, i, psi))
        if x.ndim != 1 or cur.ndim != 1 or psi.shape != (x.size, cur.size):
            raise ValueError(f"table shapes x {x.shape}, i {cur.shape}, psi {psi.shape}")
        if x.size < 2 or cur.size < 2 or np.any(np.diff(x) <= 0) or np.any(np.diff(cur) <= 0):
            raise ValueError("table openings and currents must increase strictly (>= 2 each)")
        if x[0] != 0 or cur[0] != 0 or np.any(psi[:, 0] != 0):
            raise ValueError("table must start at x = 0, i = 0 with psi = 0")
        if np.any(np.diff(psi, axis=1) <= 0):
            raise ValueError("table psi must increase strictly with i at every opening")
        if not x_ref > 0:
            raise ValueError(f"x_ref = {x_ref!r} must be > 0")
        self.x, self.i, self.p, self.x_ref = x, cur, psi, float(x_ref)
        self.u = np.log(x + x_ref)
        self.d = pchip_slopes(cur, psi)
        h = np.diff(cur)
        seg = h * (psi[:, :-1] + psi[:, 1:]) / 2 + h**2 * (self.d[:, :-1] - self.d[:, 1:]) / 12
        self.w = np.concatenate([np.zeros((x.size, 1)), np.cumsum(seg, axis=1)], axis=1)
        self.S = spline_operator(self.u)
        self.arm: TableLaw | None = None
        if psi_a is not None:
            try:
                self.arm = TableLaw(x, cur, psi_a, x_ref)
            except ValueError as exc:
                raise ValueError(str(exc).replace("psi", "psi_a")) from None

    def negative_leakage(self) -> tuple[float, float, float] | None:
        """The grid point ``(x, i, share)`` (m, A, -) of the most negative leakage share
        ``(psi - psi_a) / psi`` when it is below ``-LEAKAGE_FLOOR``; None when every point is
        within it or the table has no ``psi_a``.

        Examples
        --------
        >>> x, i = np.array([0.0, 1e-3]), np.array([0.0, 0.1])
        >>> psi = np.array([[0.0, 2.0], [0.0, 1.0]])
        >>> TableLaw(x, i, psi, 1e-5, psi_a=0.9 * psi).negative_leakage() is None
        True
        >>> TableLaw(x, i, psi, 1e-5, psi_a=np.array([[0.0, 2.0], [0.0, 1.1]])).negative_leakage()
        (0.001, 0.1, -0.1)
        """
        if self.arm is None:
            return None
        share = np.zeros_like(self.p)
        np.divide(self.p - self.arm.p, self.p, out=share, where=self.p > 0)
        j, k = np.unravel_index(int(np.argmin(share)), share.shape)
        if share[j, k] >= -LEAKAGE_FLOOR:
            return None
        return float(self.x[j]), float(self.i[k]), round(float(share[j, k]), 12)

    def shifted(self, x_s: float) -> TableLaw:
        """The same law seen from a spacer at opening ``x_s`` (m, a tabulated opening):
        openings ``x - x_s >= 0``, the same spline coordinate ``ln(x + x_ref)``.

        For a lumped armature whose contact is at ``x_s`` (e.g. a run that starts from a
        held 100 um opening). Raises ``ValueError`` if ``x_s`` is not a table opening.

        Parameters
        ----------
        x_s : float
            Opening of the spacer (the new contact), m; one of the table's openings.
        """
        j = int(np.searchsorted(self.x, x_s))
        if j >= self.x.size - 1 or not math.isclose(self.x[j], x_s, rel_tol=1e-12, abs_tol=1e-15):
            raise ValueError(f"x_s = {x_s!r} is not one of the table's openings (but the last)")
        psi_a = None if self.arm is None else self.arm.p[j:]
        return TableLaw(self.x[j:] - self.x[j], self.i, self.p[j:], self.x_ref + self.x[j], psi_a)

    # -- weights along u ---------------------------------------------------------------
    def weights(self, x: float) -> tuple[np.ndarray, np.ndarray]:
        """Spline weights ``c`` and ``dc/du`` over the table rows at opening ``x`` (m).

        Parameters
        ----------
        x : float
            Gap (armature opening), m.
        """
        u = math.log(max(x + self.x_ref, 1e-300))
        U, S = self.u, self.S
        J = U.size
        c, dc = np.zeros(J), np.zeros(J)
        j = min(max(int(np.searchsorted(U, u)) - 1, 0), J - 2)
        h = U[j + 1] - U[j]
        if u < U[0] or u > U[-1]:  # linear continuation with the end slope
            e = 0 if u < U[0] else J - 1
            a = 1.0 if e == 0 else 0.0
            b = 1.0 - a
            dc[j], dc[j + 1] = -1 / h, 1 / h
            dc += (1 - 3 * a * a) * h / 6 * S[j] + (3 * b * b - 1) * h / 6 * S[j + 1]
            c[e] = 1.0
            c += (u - U[e]) * dc
            return c, dc
        a = (U[j + 1] - u) / h
        b = 1 - a
        c[j], c[j + 1] = a, b
        c += (a**3 - a) * h * h / 6 * S[j] + (b**3 - b) * h * h / 6 * S[j + 1]
        dc[j], dc[j + 1] = -1 / h, 1 / h
        dc += (1 - 3 * a * a) * h / 6 * S[j] + (3 * b * b - 1) * h / 6 * S[j + 1]
        return c, dc

    # -- rows along i ------------------------------------------------------------------
    def rows(self, i: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Row values ``psi_j(|i|)``, ``dpsi_j/di`` and ``W'_j(|i|)`` at every opening.

        Parameters
        ----------
        i : float
            Coil current, A.
        """
        a = abs(i)
        I, P, D, W = self.i, self.p, self.d, self.w
        K = I.size
        if a >= I[-1]:
            s = a - I[-1]
            return P[:, -1] + D[:, -1] * s, D[:, -1].copy(), W[:, -1] + P[:, -1] * s + D[:, -1] * s * s / 2
        k = min(int(np.searchsorted(I, a, side="right")) - 1, K - 2)
        h = I[k + 1] - I[k]
        t = (a - I[k]) / h
        t2, t3 = t * t, t * t * t
        p0, p1, d0, d1 = P[:, k], P[:, k + 1], h * D[:, k], h * D[:, k + 1]
        psi = (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + t) * d0 + (-2 * t3 + 3 * t2) * p1 + (t3 - t2) * d1
        dpsi = (
            (6 * t2 - 6 * t) * p0 + (3 * t2 - 4 * t + 1) * d0 + (-6 * t2 + 6 * t) * p1 + (3 * t2 - 2 * t) * d1
        ) / h
        t4 = t2 * t2
        w = W[:, k] + h * (
            (t - t3 + t4 / 2) * p0
            + (t2 / 2 - 2 * t3 / 3 + t4 / 4) * d0
            + (t3 - t4 / 2) * p1
            + (-t3 / 3 + t4 / 4) * d1
        )
        return psi, dpsi, w

    # -- the law -----------------------------------------------------------------------
    def psi(self, x: float, i: float) -> float:
        """Flux linkage ``dW'/di`` (Wb) at opening ``x`` (m) and current ``i`` (A).

        Parameters
        ----------
        x : float
            Gap (armature opening), m.
        i : float
            Coil current, A.
        """
        c, _ = self.weights(x)
        return float(c @ self.rows(i)[0]) * (1.0 if i > 0 else -1.0) if i else 0.0

    def coenergy(self, x: float, i: float) -> float:
        """Co-energy ``W'(x, i)`` (J).

        Parameters
        ----------
        x : float
            Gap (armature opening), m.
        i : float
            Coil current, A.
        """
        c, _ = self.weights(x)
        return float(c @ self.rows(i)[2])

    def force(self, x: float, i: float) -> float:
        """Attraction ``f_m = -dW'/dx`` at fixed current (N, > 0 pulls the armature in).

        Parameters
        ----------
        x : float
            Gap (armature opening), m.
        i : float
            Coil current, A.
        """
        _, dc = self.weights(x)
        return -float(dc @ self.rows(i)[2]) / (x + self.x_ref)

    def derivatives(self, x: float, i: float) -> tuple[float, float]:
        """``(dpsi/di, dpsi/dx)`` (H, Wb/m) at ``(x, i)``.

        Parameters
        ----------
        x : float
            Gap (armature opening), m.
        i : float
            Coil current, A.
        """
        c, dc = self.weights(x)
        p, dp, _ = self.rows(i)
        sign = 1.0 if i > 0 else -1.0
        return float(c @ dp), (sign * float(dc @ p) / (x + self.x_ref) if i else 0.0)

    def current(self, x: float, psi: float) -> float:
        """Current ``i(psi, x)`` (A) inverting ``psi(x, i)`` at fixed ``x``.

        Parameters
        ----------
        x : float
            Gap (armature opening), m.
        psi : float
            Flux linkage, Wb.
        """
        if psi == 0.0:
            return 0.0
        c, _ = self.weights(x)
        P, D = c @ self.p, c @ self.d
        target = abs(psi)
        I = self.i
        if target >= P[-1]:
            return math.copysign(I[-1] + (target - P[-1]) / D[-1], psi)
        k = min(int(np.searchsorted(P, target, side="right")) - 1, I.size - 2)
        h = I[k + 1] - I[k]
        p0, p1, d0, d1 = P[k], P[k + 1], h * D[k], h * D[k + 1]
        lo, hi = 0.0, 1.0
        t = (target - p0) / (p1 - p0)
        for _ in range(100):
            t2, t3 = t * t, t * t * t
            f = (
                (2 * t3 - 3 * t2 + 1) * p0
                + (t3 - 2 * t2 + t) * d0
                + (-2 * t3 + 3 * t2) * p1
                + (t3 - t2) * d1
                - target
            )
            if f > 0:
                hi = t
            else:
                lo = t
            df = (
                (6 * t2 - 6 * t) * p0
                + (3 * t2 - 4 * t + 1) * d0
                + (-6 * t2 + 6 * t) * p1
                + (3 * t2 - 2 * t) * d1
            )
            tn = t - f / df if df > 0 else 0.5 * (lo + hi)
            if not lo <= tn <= hi:
                tn = 0.5 * (lo + hi)
            if abs(tn - t) <= 1e-14 or hi - lo <= 1e-16:  # quadratic: exact to rounding
                t = tn
                break
            t = tn
        return math.copysign(I[k] + h * t, psi)

    def energy(self, x: float, psi: float) -> float:
        """Stored magnetic energy ``W = psi i - W'`` (J) at flux linkage ``psi`` (Wb).

        Parameters
        ----------
        x : float
            Gap (armature opening), m.
        psi : float
            Flux linkage, Wb.
        """
        i = self.current(x, psi)
        return psi * i - self.coenergy(x, i)


def load_table_law(path: str | Path) -> TableLaw:
    """Read a table CSV of ``selfsense fem tables`` (columns ``x, i, psi, ...``).

    The spline offset ``x_ref`` is the table's residual gap (``x0_m`` of its ``.json``),
    else 12.6 um. A column ``psi_a`` (the armature's flux linkage, Wb), if present,
    becomes the law's :attr:`TableLaw.arm`.

    Parameters
    ----------
    path : str or Path
    """
    import json

    path = Path(path)
    with open(path) as fh:
        head = fh.readline().strip().split(",")
    if head[:3] != ["x", "i", "psi"]:
        raise ValueError(f"{path}: header starts {','.join(head[:3])!r}, expected 'x,i,psi'")
    d = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    x, cur = np.unique(d[:, 0]), np.unique(d[:, 1])
    if d.shape[0] != x.size * cur.size:
        raise ValueError(f"{path}: {d.shape[0]} rows do not form a {x.size} x {cur.size} grid")
    d = d[np.lexsort((d[:, 1], d[:, 0]))]
    js = path.with_suffix(".json")
    x_ref = json.loads(js.read_text()).get("x0_m", 12.6e-6) if js.exists() else 12.6e-6
    psi_a = d[:, head.index("psi_a")].reshape(x.size, cur.size) if "psi_a" in head else None
    try:
        return TableLaw(x, cur, d[:, 2].reshape(x.size, cur.size), x_ref, psi_a)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None
