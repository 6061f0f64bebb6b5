"""Armature motion: the gap band deforms, everything below it moves rigidly.

The mesh of :func:`fem.mesh.build_mesh` has the same topology for every opening ``x``:
the armature and the air below it translate, and only the ``n_gap`` rows of the gap
band ``-g <= Y <= 0`` stretch. For bilinear rectangles the band's air stiffness is
exactly ``s K_xx + K_yy / s`` with ``s = g / g_ref`` (element height ``g / n_gap``),
and the eggshell force matrix is ``Q_fixed + Q_yy (g_ref / g)^2``, so
:class:`GapBand` gives ``K(g)`` and ``Q(g)`` without re-assembly.

Only entries among the band's nodes change with ``g``. :class:`BandSolver` exploits it:
with the unknowns split into band nodes ``B`` and the rest ``O`` (field and current),
``S_OO`` is factorised once, ``X = S_OO^-1 S_OB`` stored, and every step only forms and
factorises the small dense Schur complement ``S_BB(g) - S_BO X`` (|B| ~ 3 x 60).

Nodal values move with the mesh, so in the rigidly moving armature ``dA/dt`` is the
material derivative and the motional EMF is included; the band is air (sigma = 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import Problem
from .materials import MU0
from .statics import shell_function

__all__ = ["GapBand", "BandSolver", "moved_points", "single_thread_blas"]


def single_thread_blas():
    """Context limiting BLAS/LAPACK to one thread (``threadpoolctl``, if installed).

    The Schur complement is small and dense; on a loaded machine a multi-threaded BLAS
    makes its factorisation 10-100 times slower (measured: 0.5 ms vs 30-100 ms).
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - optional
        import contextlib

        return contextlib.nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


def moved_points(P: Problem, g: float) -> np.ndarray:
    """Node coordinates (2, n) for the gap ``g`` (m) from the reference mesh of ``P``."""
    g_ref = P.tm.geometry.gap
    p = P.tm.mesh.p.copy()
    Y = p[1]
    below = Y <= -g_ref * (1 - 1e-12)
    band = (Y > -g_ref * (1 - 1e-12)) & (Y < 0)
    p[1, below] = Y[below] - (g - g_ref)
    p[1, band] = Y[band] * (g / g_ref)
    return p


class GapBand:
    """Gap-dependent matrices of the half model (linear materials).

    Parameters
    ----------
    P : Problem
        Assembled at the reference opening (its geometry's ``x``).
    """

    def __init__(self, P: Problem):
        from skfem import Basis, BilinearForm, ElementQuad1, asm

        if P.nonlinear:
            raise ValueError("GapBand needs linear materials (nonlinear: re-assemble per step)")
        self.P = P
        tm = P.tm
        self.g_ref = tm.geometry.gap
        Yc = tm.mesh.p[1, tm.mesh.t].mean(axis=0)
        self.band_elements = np.nonzero((Yc > -self.g_ref) & (Yc < 0))[0]
        self.band_nodes = np.unique(tm.mesh.t[:, self.band_elements])
        bb = Basis(tm.mesh, ElementQuad1(), intorder=2, elements=self.band_elements)
        nu0 = 1 / MU0

        @BilinearForm
        def kxx(u, v, w):
            return nu0 * u.grad[0] * v.grad[0]

        @BilinearForm
        def kyy(u, v, w):
            return nu0 * u.grad[1] * v.grad[1]

        self.Kxx = asm(kxx, bb).tocsr()
        self.Kyy = asm(kyy, bb).tocsr()
        self.K_fixed = (P.stiffness() - self.Kxx - self.Kyy).tocsr()
        xi = bb.interpolate(shell_function(P))

        @BilinearForm
        def qyy(u, v, w):   # the only eggshell term scaling as 1/g^2 in the band
            return -nu0 * (-0.5 * u.grad[1] * v.grad[1] * w["xi"].grad[1])

        from .statics import eggshell_matrix
        self.Qyy = (P.k * asm(qyy, bb, xi=xi)).tocsr()
        self.Q_fixed = (eggshell_matrix(P) - self.Qyy).tocsr()

    def K(self, g: float):
        """Stiffness (per unit depth, half model) at the gap ``g`` (m)."""
        s = g / self.g_ref
        return self.K_fixed + s * self.Kxx + self.Kyy / s

    def Q(self, g: float):
        """Eggshell force matrix at the gap ``g``: ``f_m = A @ Q(g) @ A`` (N)."""
        return self.Q_fixed + self.Qyy * (self.g_ref / g) ** 2

    def force(self, A, g: float) -> float:
        return float(A @ (self.Q_fixed @ A) + (self.g_ref / g) ** 2 * (A @ (self.Qyy @ A)))

    def energy(self, A, g: float) -> float:
        """Magnetic energy of the full model (J)."""
        s = g / self.g_ref
        return 0.5 * self.P.k * float(A @ (self.K_fixed @ A) + s * (A @ (self.Kxx @ A))
                                      + (A @ (self.Kyy @ A)) / s)


def _flush(a: np.ndarray) -> np.ndarray:
    """Zero the entries below 1e-250 of the largest: subnormal numbers (from the decaying
    tail of ``S_OO^-1 S_OB``) make dense LAPACK calls about 100 times slower."""
    a[np.abs(a) < 1e-250 * np.abs(a).max()] = 0.0
    return a


@dataclass
class BandSolver:
    """Solve ``(S_fixed + s S1 + S2 / s) u = b`` for many ``s`` with one sparse LU.

    ``S1``, ``S2`` must be nonzero only in the rows and columns ``band`` (indices into
    ``u``). The Schur complement on ``band`` is formed densely per ``s``.
    """

    S_fixed: object
    S1: object
    S2: object
    band: np.ndarray

    def __post_init__(self):
        from scipy.sparse.linalg import splu

        n = self.S_fixed.shape[0]
        B = np.asarray(self.band)
        O = np.setdiff1d(np.arange(n), B)
        S = self.S_fixed.tocsr()
        self._O, self._B = O, B
        # minimum degree on A^T + A: 35 % less fill than COLAMD on the lock (faster solves)
        self._lu = splu(S[O][:, O].tocsc(), permc_spec="MMD_AT_PLUS_A")
        S_OB = S[O][:, B].toarray()
        self._X = _flush(self._lu.solve(S_OB))                   # S_OO^-1 S_OB
        self._C0 = _flush(S[B][:, B].toarray() - S[B][:, O] @ self._X)   # fixed Schur part
        self._S_BO = S[B][:, O].tocsr()
        self._S1 = self.S1.tocsr()[B][:, B].toarray()
        self._S2 = self.S2.tocsr()[B][:, B].toarray()
        self._cache = (None, None)

    def prepare(self, b: np.ndarray) -> np.ndarray:
        """The gap-independent part ``S_OO^-1 b_O`` of a solve (one sparse LU solve):
        pass it to :meth:`solve` for every gap tried with the same right-hand side."""
        return self._lu.solve(b[self._O])

    def _band(self, s: float, b: np.ndarray, y: np.ndarray) -> np.ndarray:
        import scipy.linalg as sl

        if self._cache[0] != s:
            C = self._C0 + s * self._S1 + self._S2 / s
            self._cache = (s, sl.lu_factor(C, check_finite=False))
        return sl.lu_solve(self._cache[1], b[self._B] - self._S_BO @ y, check_finite=False)

    def solve(self, s: float, b: np.ndarray, y: np.ndarray | None = None) -> np.ndarray:
        """``u`` at the gap ratio ``s``; ``y`` from :meth:`prepare` (computed if absent)."""
        y = self.prepare(b) if y is None else y
        uB = self._band(s, b, y)
        u = np.empty_like(b)
        u[self._B] = uB
        u[self._O] = y - self._X @ uB
        return u

    def solve_at(self, s: float, b: np.ndarray, y: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Only the entries ``idx`` of the solution (cheap: the dense back-substitution
        runs over those rows only), e.g. the unknowns the force needs."""
        uB = self._band(s, b, y)
        if not hasattr(self, "_rows") or self._rows[0] is not idx:
            where = -np.ones(b.size, dtype=int)
            where[self._O] = np.arange(self._O.size)
            iO = where[idx]
            inB = np.isin(idx, self._B)
            posB = np.searchsorted(self._B, idx[inB])
            self._rows = (idx, iO, inB, posB, self._X[iO[~inB]])
        _, iO, inB, posB, Xr = self._rows
        out = np.empty(idx.size)
        out[inB] = uB[posB]
        out[~inB] = y[iO[~inB]] - Xr @ uB
        return out
