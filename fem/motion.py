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
factorises (Cholesky: it is symmetric positive definite for the lock) the small dense
Schur complement ``S_BB(g) - S_BO X`` (|B| ~ 3 x 60), or solves it by a Neumann series
from the factorisation at a nearby gap; given the band's node grid it factorises it in
the band's modes along X on the band's two boundary rows (:mod:`fem.band_modes`).
Without the band ``S_OO`` falls apart in the core side and the armature side; given the
rows where right-hand sides can be nonzero, :class:`BandSolver` solves each part apart
(a part with a few such rows, the core side with its circuit row, by stored responses).
:class:`BandQuadratic` evaluates a quadratic form of the solution (the eggshell force)
from the band unknowns without recovering the field.

Nodal values move with the mesh, so in the rigidly moving armature ``dA/dt`` is the
material derivative and the motional EMF is included; the band is air (sigma = 0).
"""

from __future__ import annotations

from dataclasses import dataclass
from math import log as _log
from typing import Any

import numpy as np
from scipy.linalg.lapack import dpotrf as _potrf, dpotrs as _potrs

try:  # the kernel behind scipy.sparse's CSR @ vector, without its per-call dispatch
    from scipy.sparse._sparsetools import csr_matvec as _csr_matvec
except ImportError:  # pragma: no cover - private scipy module moved: use the public path
    _csr_matvec = None

from .assembly import Problem
from .band_modes import BandModes
from .materials import MU0
from .statics import shell_function

__all__ = ["GapBand", "BandSolver", "BandQuadratic", "moved_points", "single_thread_blas"]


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
    """Node coordinates (2, n) for the gap ``g`` (m) from the reference mesh of ``P``.

    Parameters
    ----------
    P : Problem
        The assembled problem (its reference mesh).
    g : float
        Gap, m.
    """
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
    nonlinear : bool
        Accept B-H materials (:mod:`fem.dynamics_bh`): the band is air either way, its
        matrices and the force are exact; ``K_fixed`` is then the zero-field stiffness
        outside the band and the caller adds the iron's field-dependent part.
    """

    def unknowns(self, P: Problem) -> np.ndarray:
        """Positions of the band's free nodes among the free unknowns ``P.free`` (the
        Dirichlet nodes of the band are dropped).

        Parameters
        ----------
        P : Problem
            The assembled problem the band belongs to.
        """
        pos = -np.ones(P.ndof, dtype=int)
        pos[P.free] = np.arange(P.free.size)
        u = pos[self.band_nodes]
        return u[u >= 0]

    def grid(self, P: Problem) -> tuple[np.ndarray, np.ndarray]:
        """Column and row (0 at ``Y = 0``) of the band's free nodes on the band's node
        grid, in the order of :meth:`unknowns` (for :class:`BandSolver`'s ``grid``).

        Parameters
        ----------
        P : Problem
            The assembled problem the band belongs to.
        """
        pos = -np.ones(P.ndof, dtype=int)
        pos[P.free] = np.arange(P.free.size)
        nodes = self.band_nodes[pos[self.band_nodes] >= 0]
        x, y = P.tm.mesh.p[0, nodes], P.tm.mesh.p[1, nodes]
        ys = np.unique(y)
        return np.searchsorted(np.unique(x), x), ys.size - 1 - np.searchsorted(ys, y)

    def __init__(self, P: Problem, nonlinear: bool = False):
        from skfem import Basis, BilinearForm, ElementQuad1, asm

        if P.nonlinear and not nonlinear:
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
        def qyy(u, v, w):  # the only eggshell term scaling as 1/g^2 in the band
            return -nu0 * (-0.5 * u.grad[1] * v.grad[1] * w["xi"].grad[1])

        from .statics import eggshell_matrix

        self.Qyy = (P.k * asm(qyy, bb, xi=xi)).tocsr()
        self.Q_fixed = (eggshell_matrix(P) - self.Qyy).tocsr()

    def K(self, g: float):
        """Stiffness (per unit depth, half model) at the gap ``g`` (m).

        Parameters
        ----------
        g : float
            Gap, m.
        """
        s = g / self.g_ref
        return self.K_fixed + s * self.Kxx + self.Kyy / s

    def Q(self, g: float):
        """Eggshell force matrix at the gap ``g``: ``f_m = A @ Q(g) @ A`` (N).

        Parameters
        ----------
        g : float
            Gap, m.
        """
        return self.Q_fixed + self.Qyy * (self.g_ref / g) ** 2

    def force(self, A, g: float) -> float:
        """Eggshell force on the armature at the gap ``g``, N.

        Parameters
        ----------
        A : ndarray
            Nodal vector potential, Wb/m.
        g : float
            Gap, m.
        """
        return float(A @ (self.Q_fixed @ A) + (self.g_ref / g) ** 2 * (A @ (self.Qyy @ A)))

    def energy(self, A, g: float) -> float:
        """Magnetic energy of the full model (J).

        Parameters
        ----------
        A : ndarray
            Nodal vector potential, Wb/m.
        g : float
            Gap, m.
        """
        s = g / self.g_ref
        return (
            0.5
            * self.P.k
            * float(A @ (self.K_fixed @ A) + s * (A @ (self.Kxx @ A)) + (A @ (self.Kyy @ A)) / s)
        )


def _flush(a: np.ndarray) -> np.ndarray:
    """Zero the entries below 1e-250 of the largest: subnormal numbers (from the decaying
    tail of ``S_OO^-1 S_OB``) make dense LAPACK calls about 100 times slower."""
    a[np.abs(a) < 1e-250 * np.abs(a).max()] = 0.0
    return a


class _MatVec:
    """``A @ x`` for a sparse ``A`` (CSR) through scipy's own kernel, bitwise equal to
    ``A @ x``: scipy.sparse's per-call dispatch costs 5-10 us, and a moving step makes
    about ten products with small matrices (measured: 0.05-0.08 ms of a 0.86 ms step)."""

    def __init__(self, A):
        A = A.tocsr()
        self.A = A
        self.shape = A.shape
        self._args = (A.shape[0], A.shape[1], A.indptr, A.indices, A.data)

    def __matmul__(self, x: np.ndarray) -> np.ndarray:
        if _csr_matvec is None or x.dtype != np.float64 or self.A.dtype != np.float64:
            return self.A @ x
        out = np.zeros(self.shape[0])
        _csr_matvec(*self._args, np.ascontiguousarray(x), out)
        return out


class _DataMatVec:
    """``A @ x`` for the CSR matrix of the pattern ``(n, m, indptr, indices)`` and the
    values ``data`` (scipy's kernel, no matrix object built)."""

    def __init__(self, pattern: tuple, data: np.ndarray):
        self._args = (*pattern, data)
        self._n = pattern[0]

    def __matmul__(self, x: np.ndarray) -> np.ndarray:
        out = np.zeros(self._n)
        _csr_matvec(*self._args, np.ascontiguousarray(x), out)
        return out


class _ModalProduct:
    """``(d1 S1 + d2 S2) v`` in the band's modal unknowns (:meth:`BandModes.product`)."""

    def __init__(self, modes: BandModes, d1: float, d2: float):
        self.modes, self.d1, self.d2 = modes, d1, d2

    def __matmul__(self, vh: np.ndarray) -> np.ndarray:
        return self.modes.product(self.d1, self.d2, vh)


def _drop_interior_residues(S, band: np.ndarray, grid: tuple | None, rtol: float = 1e-12):
    """``S`` without its entries in the rows and columns of the band's interior nodes
    (grid rows other than the first and last) when those are rounding residues (below
    ``rtol`` of the largest entry: ``K - K_xx - K_yy`` leaves 4e-16 there); else ``S``."""
    if grid is None:
        return S
    iy = np.asarray(grid[1])
    inner = np.asarray(band)[(iy > 0) & (iy < iy.max())]
    if inner.size == 0:
        return S
    drop = np.zeros(S.shape[0], dtype=bool)
    drop[inner] = True
    c = S.tocoo()
    k = drop[c.row] | drop[c.col]
    if k.any() and np.abs(c.data[k]).max() > rtol * np.abs(c.data).max():
        return S  # real entries there: not the band's interior
    return type(S)((c.data[~k], (c.row[~k], c.col[~k])), shape=S.shape).tocsr()


class _LowRank:
    """A dense matrix as ``L @ R`` truncated where its singular values fall below ``rtol``
    of the largest (rounding level), when that is cheaper to apply; else itself.

    The couplings from the band to the conductors or to the force shell are smooth
    (diffusion and Laplace responses): on the lock their numerical rank is 40-60 of 165.
    """

    def __init__(self, A: np.ndarray, rtol: float = 1e-15):
        m, n = A.shape
        self.A = self.L = self.R = None
        if min(m, n) > 16:
            U, sv, Vt = np.linalg.svd(A, full_matrices=False)
            r = int(np.sum(sv > rtol * sv[0])) if sv.size and sv[0] > 0 else 0
            if r * (m + n) < 0.7 * m * n:
                self.L = np.ascontiguousarray(U[:, :r] * sv[:r])
                self.R = np.ascontiguousarray(Vt[:r])
                return
        self.A = np.ascontiguousarray(A)

    def __matmul__(self, v: np.ndarray) -> np.ndarray:
        return self.A @ v if self.A is not None else self.L @ (self.R @ v)


class _PartsSolve:
    """``S_OO^-1 b_O`` for right-hand sides that vanish outside the rows ``src`` (positions
    in ``O``), by the uncoupled parts of ``S_OO`` (its connected components).

    Removing the gap band splits the lock's mesh in two: the core side (core, coil and
    the circuit row) and the armature side. A part whose right-hand side has at most
    ``max_dense`` entries (the core side: the circuit row alone when the core does not
    conduct) is solved by its stored responses ``S_OO^-1 e_j`` (``max_dense`` scaled
    columns instead of a sparse solve), a part with none is zero, and every other part
    by its own sparse LU (the whole LU when ``S_OO`` does not fall apart). Equal to one solve with the
    LU of the whole ``S_OO`` to rounding.

    Parameters
    ----------
    S_OO : sparse matrix (m, m)
        The matrix without the band.
    lu : SuperLU
        Its factorisation (for the stored responses).
    src : ndarray of int
        Positions (in ``0..m-1``) where right-hand sides can be nonzero.
    max_dense : int
        Most right-hand side entries of a part solved by stored responses.
    """

    def __init__(self, S_OO, lu, src: np.ndarray, max_dense: int = 4):
        from scipy.sparse.csgraph import connected_components
        from scipy.sparse.linalg import splu

        m = S_OO.shape[0]
        pat = abs(S_OO.tocsr())
        self.n_parts, lab = connected_components(pat + pat.T, directed=False)
        src = np.unique(np.asarray(src))
        self.parts: list = []  # (rows, kind, data)
        for c in range(self.n_parts):
            rows = np.flatnonzero(lab == c)
            sc = src[lab[src] == c]
            if sc.size == 0:
                continue  # no right-hand side there: that part of y is zero
            if sc.size <= max_dense:
                E = np.zeros((m, sc.size))
                E[sc, np.arange(sc.size)] = 1.0
                self.parts.append((rows, "dense", (sc, np.ascontiguousarray(lu.solve(E)[rows]))))
            elif rows.size == m:  # one part: the whole LU
                self.parts.append((rows, "lu", lu))
            else:
                sub = S_OO.tocsr()[rows][:, rows].tocsc()
                self.parts.append((rows, "lu", splu(sub, permc_spec="MMD_AT_PLUS_A")))
        self.m = m

    def solve(self, bO: np.ndarray) -> np.ndarray:
        """``S_OO^-1 bO`` (``bO`` zero outside ``src``).

        Parameters
        ----------
        bO : ndarray (m,)
            Right-hand side on ``O``.
        """
        y = np.zeros(self.m)
        for rows, kind, data in self.parts:
            if kind == "lu":
                y[rows] = data.solve(bO[rows])
            else:
                sc, W = data
                y[rows] = W @ bO[sc]
        return y


@dataclass
class BandSolver:
    """Solve ``(S_fixed + s S1 + S2 / s) u = b`` for many ``s`` with one sparse LU.

    ``S1``, ``S2`` must be nonzero only in the rows and columns ``band`` (indices into
    ``u``). The Schur complement ``C(s) = C0 + s S1_BB + S2_BB / s`` on ``band`` is dense;
    per new ``s`` it is either factorised (Cholesky when ``C0``, ``S1``, ``S2`` are
    symmetric, as for the lock: the circuit row is a scaled copy of its column, LU
    otherwise), or, when ``s`` is close to the ``s_ref`` of the stored factorisation,
    solved by the Neumann series ``z = sum_k (-C(s_ref)^-1 dC)^k C(s_ref)^-1 r`` with the
    sparse ``dC = (s - s_ref) S1_BB + (1/s - 1/s_ref) S2_BB``. For positive semidefinite
    ``C0, S1, S2`` its ratio is at most ``eps = max(|s/s_ref - 1|, |s_ref/s - 1|)``; it is
    used when ``eps^kmax`` reaches the tolerance within ``kmax`` terms (each costs one
    dense triangular solve pair, ``kmax`` about a factorisation's cost), and it is
    iterated until the last term is below ``tol`` of the sum (else: factorise).

    Parameters
    ----------
    S_fixed, S1, S2 : sparse matrices (n, n)
    band : ndarray of int
    tol : float
        Relative size (max norm) of the last Neumann term at which the series stops (-).
    kmax : int, optional
        Most Neumann terms before a factorisation is cheaper (default ``max(2, |B| // 40)``,
        in the band's modes ``max(3, 2 nx // 30)``, from the measured cost ratio of a
        Cholesky factorisation to a dense solve).
    grid : tuple of two ndarrays of int, optional
        ``(ix, iy)`` of the band positions on the band's node grid
        (:meth:`GapBand.grid`): the band is then factorised in its modes along X on its
        two boundary rows (:class:`fem.band_modes.BandModes`) when ``S1, S2`` have that
        tensor structure and that is cheaper (the rounding residues of ``S_fixed`` in the
        interior rows, below 1e-12 of its largest entry, dropped).
    rhs_rows : ndarray of int, optional
        Indices (into ``u``) outside which every right-hand side given to
        :meth:`prepare` vanishes: ``S_OO``'s uncoupled parts are then solved apart, a
        part with at most four of those rows by its stored responses
        (:class:`_PartsSolve`; for the lock the core side, whose right-hand side is the
        circuit row alone, so that a step's sparse solve covers the armature side only).
    """

    S_fixed: Any  # scipy.sparse matrices
    S1: Any
    S2: Any
    band: np.ndarray
    tol: float = 1e-14
    kmax: int | None = None
    grid: tuple | None = None
    rhs_rows: np.ndarray | None = None

    def __post_init__(self):
        from scipy.sparse.linalg import splu

        n = self.S_fixed.shape[0]
        B = np.asarray(self.band)
        O = np.setdiff1d(np.arange(n), B)
        S = _drop_interior_residues(self.S_fixed.tocsr(), B, self.grid)
        self._O, self._B = O, B
        # minimum degree on A^T + A: 35 % less fill than COLAMD on the lock (faster solves)
        self._lu = splu(S[O][:, O].tocsc(), permc_spec="MMD_AT_PLUS_A")
        S_OB = S[O][:, B].toarray()
        self._X = _flush(self._lu.solve(S_OB))  # S_OO^-1 S_OB
        self._parts = None
        if self.rhs_rows is not None:
            where = -np.ones(n, dtype=int)
            where[O] = np.arange(O.size)
            src = where[np.asarray(self.rhs_rows)]
            self._parts = _PartsSolve(S[O][:, O], self._lu, src[src >= 0])
        self._C0 = _flush(S[B][:, B].toarray() - S[B][:, O] @ self._X)  # fixed Schur part
        self._S_BO = _MatVec(S[B][:, O])
        S1B = self.S1.tocsr()[B][:, B]
        S2B = self.S2.tocsr()[B][:, B]
        self._S1B, self._S2B = _MatVec(S1B), _MatVec(S2B)
        patc = (abs(S1B) + abs(S2B)).tocsr()
        patc.sort_indices()
        pat = patc.tocoo()  # in the CSR order of patc
        nb = B.size
        self._flat = pat.row * nb + pat.col  # band-block entries
        self._flatF = pat.col * nb + pat.row  # the same in Fortran order
        self._pr, self._pc = pat.row, pat.col
        self._C0F = np.asfortranarray(self._C0)
        self._Cbuf = np.empty_like(self._C0F, order="F")  # Cholesky work array
        self._CbufF = self._Cbuf.reshape(-1, order="F")  # a flat view of it
        self._v1 = np.asarray(S1B[pat.row, pat.col]).ravel()
        self._v2 = np.asarray(S2B[pat.row, pat.col]).ravel()
        # dC = d1 S1_BB + d2 S2_BB of a Neumann series as one CSR matrix on the pattern
        # of both (its values set once per series): one product per term, not two
        self._dC_args = (nb, nb, patc.indptr, patc.indices)

        def sym(a):
            a = a.toarray() if hasattr(a, "toarray") else a
            m = np.abs(a).max()
            return m == 0 or np.abs(a - a.T).max() <= 1e-12 * m

        self.symmetric = bool(sym(self._C0) and sym(S1B) and sym(S2B))
        self._modes = None  # the band in its modes along X (BandModes), when cheaper
        if self.symmetric and self.grid is not None:
            modes = BandModes.build(self._C0, S1B, S2B, self.grid)
            if modes is not None and modes.flops < 0.7 * nb**3 / 3:
                self._modes = modes
        # a factorisation costs about |B| / 40 dense solves; in the band's modes about
        # 2 nx / 30 and at least 3 (measured: 3.5 and 5.6 for 2 nx = 110 and 180)
        k0 = max(2, nb // 40) if self._modes is None else max(3, 2 * self._modes.nx // 30)
        self.kmax = self._kmax = k0 if self.kmax is None else self.kmax
        self._rows = {}
        self._cache: tuple = (None, None, None)  # (s, kind, factorisation)
        self._last = None  # (y, band rhs, its solve, s of that factorisation)
        self.factorizations = 0  # dense factorisations of the Schur complement
        self.neumann_terms = 0  # Neumann terms (dense solves) instead of those

    def prepare(self, b: np.ndarray) -> np.ndarray:
        """The gap-independent part ``S_OO^-1 b_O`` of a solve (one sparse LU solve):
        pass it to :meth:`solve` for every gap tried with the same right-hand side.

        Parameters
        ----------
        b : ndarray
            Right-hand side.
        """
        if self._parts is not None:
            return self._parts.solve(b[self._O])
        return self._lu.solve(b[self._O])

    def _factor(self, s: float):
        import scipy.linalg as sl

        def form():
            C = self._C0.copy()
            C.flat[self._flat] += s * self._v1 + self._v2 / s
            return C

        fac = None
        if self._modes is not None:
            got = self._modes.factor(s)
            if got is not None:
                fac = ("modes", got)
            else:  # not positive definite: the whole band from now on
                self._modes, self._last = None, None
        if fac is None and self.symmetric:
            # LAPACK's Cholesky in place in a preallocated Fortran-order buffer (what
            # cho_factor(lower=True) computes, without its checks, copies and allocation)
            C = self._Cbuf
            C[...] = self._C0F
            self._CbufF[self._flatF] += s * self._v1 + self._v2 / s  # (pr, pc): no repeats
            c, info = _potrf(C, lower=1, clean=0, overwrite_a=1)
            if info == 0:
                fac = ("chol", (c, True))
            # info > 0: symmetric but indefinite: LU below
        if fac is None:
            fac = ("lu", sl.lu_factor(form(), overwrite_a=True, check_finite=False))
        self._cache = (s, fac[0], fac[1])
        self.factorizations += 1

    def _dC(self, d1: float, d2: float):
        """``d1 S1_BB + d2 S2_BB`` as a matrix-vector product on their joint pattern
        (in modal unknowns when the band is factorised in its modes)."""
        if self._modes is not None:
            return _ModalProduct(self._modes, d1, d2)
        data = d1 * self._v1 + d2 * self._v2
        if _csr_matvec is None:  # pragma: no cover - private scipy module moved
            import scipy.sparse as sp

            return sp.csr_matrix((data, self._dC_args[3], self._dC_args[2]), shape=self._dC_args[:2])
        return _DataMatVec(self._dC_args, data)

    def _csolve(self, r: np.ndarray) -> np.ndarray:
        import scipy.linalg as sl

        _, kind, fac = self._cache
        if kind == "modes":
            return self._modes.solve(fac, r)
        if kind == "chol":
            return _potrs(fac[0], r, lower=1)[0]  # cho_solve without its checks
        return sl.lu_solve(fac, r, check_finite=False)

    def band_solution(self, s: float, b: np.ndarray, y: np.ndarray) -> np.ndarray:
        """The band unknowns ``u_B`` at the gap ratio ``s`` (``y`` from :meth:`prepare`).

        For the same ``y`` object (another gap with the same right-hand side, e.g. the
        corrector pass) the band right-hand side and its solve with the stored
        factorisation are reused.

        Parameters
        ----------
        s : float
            Gap ratio ``g / g_ref`` (-).

        b : ndarray
            Right-hand side.

        y : ndarray
            ``S_OO^-1 b_O`` from :meth:`prepare`.
        """
        modes = self._modes  # None: band unknowns; else r, z in modal unknowns
        out = modes.from_modes if modes is not None else (lambda z: z)
        last = self._last
        if last is not None and last[0] is y:
            r, z0 = last[1], last[2] if last[3] == self._cache[0] else None
        else:
            r, z0 = b[self._B] - self._S_BO @ y, None
            if modes is not None:
                r = modes.to_modes(r)
        s_ref = self._cache[0]
        if s_ref is not None and s != s_ref:
            eps = max(abs(s / s_ref - 1.0), abs(s_ref / s - 1.0))
            if eps < 0.5 and _log(self.tol) >= self._kmax * _log(eps):
                d1, d2 = s - s_ref, 1.0 / s - 1.0 / s_ref
                if z0 is None:
                    z0 = self._csolve(r)
                    self._last = (y, r, z0, s_ref)
                z = d = z0
                size = np.abs(d).max()
                dC = self._dC(d1, d2)
                for _ in range(self._kmax + 2):
                    d = -self._csolve(dC @ d)
                    z = z + d
                    self.neumann_terms += 1
                    new = np.abs(d).max()
                    q = new / size if size else 0.0  # measured ratio of the series
                    size = new
                    # the rest of the series, q/(1-q) of the last term, below tol of z
                    if q < 0.5 and new * q / (1.0 - q) <= self.tol * np.abs(z).max():
                        return out(z)
                # not converged (matrices not semidefinite): factorise below
        if self._cache[0] != s:
            self._factor(s)
            z0 = None
            if self._modes is not modes:  # fell back to the whole band: start again
                return self.band_solution(s, b, y)
        if z0 is None:
            z0 = self._csolve(r)
            self._last = (y, r, z0, s)
        return out(z0)

    def recover(self, y: np.ndarray, uB: np.ndarray, idx: np.ndarray | None = None) -> np.ndarray:
        """The solution (or its entries ``idx``, reusing the rows of ``S_OO^-1 S_OB`` stored
        per ``idx`` object) from ``y`` and the band unknowns ``uB``.

        Parameters
        ----------
        y : ndarray
            ``S_OO^-1 b_O`` from :meth:`prepare`.

        uB : ndarray
            Band unknowns from :meth:`band_solution`.

        idx : ndarray, optional
            Indices of the wanted unknowns (default all).
        """
        if idx is None:
            u = np.empty(y.size + uB.size)
            u[self._B] = uB
            u[self._O] = y - self._X @ uB
            return u
        _, iOo, inB, notB, posB, Xr = self.rows(idx)
        out = np.empty(idx.size)
        out[inB] = uB[posB]  # inB, notB: integer positions in idx
        out[notB] = y[iOo] - Xr @ uB
        return out

    def rows(self, idx: np.ndarray) -> tuple:
        """The rows ``idx`` of ``S_OO^-1 S_OB`` (compressed) that :meth:`recover` uses,
        computed once per ``idx`` object (call it at set-up to keep it out of the steps).

        Parameters
        ----------
        idx : ndarray
            Indices of the wanted unknowns.
        """
        rows = self._rows.get(id(idx))
        if rows is None or rows[0] is not idx:
            where = -np.ones(self._O.size + self._B.size, dtype=int)
            where[self._O] = np.arange(self._O.size)
            iO = where[idx]
            inB = np.isin(idx, self._B)
            posB = np.searchsorted(self._B, idx[inB])
            rows = self._rows[id(idx)] = (
                idx,
                iO[~inB],
                np.flatnonzero(inB),
                np.flatnonzero(~inB),
                posB,
                _LowRank(self._X[iO[~inB]]),
            )
        return rows

    def functional(self, w: np.ndarray, y: np.ndarray, uB: np.ndarray) -> float:
        """``w . u`` from ``y`` and ``uB`` without recovering ``u`` (``X^T w`` stored per
        ``w`` object).

        Parameters
        ----------
        w : ndarray
            Weights of the functional (a vector of length n).

        y : ndarray
            ``S_OO^-1 b_O`` from :meth:`prepare`.

        uB : ndarray
            Band unknowns from :meth:`band_solution`.
        """
        key = ("w", id(w))
        got = self._rows.get(key)
        if got is None or got[0] is not w:
            wO = w[self._O]
            got = self._rows[key] = (w, wO, w[self._B] - self._X.T @ wO)
        return float(got[1] @ y + got[2] @ uB)

    def solve(self, s: float, b: np.ndarray, y: np.ndarray | None = None) -> np.ndarray:
        """``u`` at the gap ratio ``s``; ``y`` from :meth:`prepare` (computed if absent).

        Parameters
        ----------
        s : float
            Gap ratio ``g / g_ref`` (-).

        b : ndarray
            Right-hand side.

        y : ndarray, optional
            ``S_OO^-1 b_O`` from :meth:`prepare` (computed when omitted).
        """
        y = self.prepare(b) if y is None else y
        return self.recover(y, self.band_solution(s, b, y))

    def solve_at(self, s: float, b: np.ndarray, y: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Only the entries ``idx`` of the solution (cheap: the dense back-substitution
        runs over those rows only), e.g. the unknowns the force needs.

        Parameters
        ----------
        s : float
            Gap ratio ``g / g_ref`` (-).

        b : ndarray
            Right-hand side.

        y : ndarray
            ``S_OO^-1 b_O`` from :meth:`prepare`.

        idx : ndarray
            Indices of the wanted unknowns.
        """
        return self.recover(y, self.band_solution(s, b, y), idx)

    def quadratic(self, Q) -> BandQuadratic:
        """The quadratic form ``u . Q u`` (sparse ``Q``, n x n) of the solution as a
        function of ``y`` and ``uB`` (see :class:`BandQuadratic`), stored per ``Q`` object.

        Parameters
        ----------
        Q : sparse matrix
            The form's matrix, n x n.
        """
        key = ("q", id(Q))
        got = self._rows.get(key)
        if got is None or got[0] is not Q:
            got = self._rows[key] = (Q, BandQuadratic(self, Q))
        return got[1]


class BandQuadratic:
    """``u . Q u`` for ``u_O = y - X uB``, ``u_B = uB`` of a :class:`BandSolver`:
    ``c0(y) + 2 g(y) . uB + uB . H uB`` with ``c0 = y.Q_OO y``, ``g = G^T y``,
    ``G = Q_OB - Q_OO X`` and ``H = Q_BB - X^T G - Q_OB^T X`` (symmetric part of ``Q``,
    restricted to its support). ``c0, g`` cost one pass over the support per ``y``; every
    further ``uB`` (another gap with the same right-hand side) costs ``|B|^2``.

    Parameters
    ----------
    solver : BandSolver
        The solver whose band unknowns parametrise ``u``.
    Q : sparse matrix
        The form's matrix, n x n.
    """

    def __init__(self, solver: BandSolver, Q):
        Q = Q.tocsr()
        Qs = ((Q + Q.T) * 0.5).tocsr()
        Qs.eliminate_zeros()
        c = Qs.tocoo()
        sup = np.unique(np.r_[c.row, c.col])
        O, B = solver._O, solver._B
        inB = np.isin(sup, B)
        so = sup[~inB]
        where = -np.ones(O.size + B.size, dtype=int)
        where[O] = np.arange(O.size)
        self._iO = where[so]
        Q_BB = Qs[B][:, B].tocsr()
        self._y: np.ndarray | None = None
        if so.size == 0:  # support in the band only (e.g. the 1/g^2 term)
            self._H = _MatVec(Q_BB)
            return
        Xo = solver._X[self._iO]
        Q_OO = Qs[so][:, so].tocsr()
        Q_OB = Qs[so][:, B].toarray()
        G = Q_OB - Q_OO @ Xo
        Hc = -(Xo.T @ G + Q_OB.T @ Xo)  # H = Q_BB + Hc, Hc of low rank
        self._Q_OO, self._Gt = _MatVec(Q_OO), _LowRank(G.T)
        self._H, self._Hc = _MatVec(Q_BB), _LowRank(0.5 * (Hc + Hc.T))

    def __call__(self, y: np.ndarray, uB: np.ndarray) -> float:
        if self._iO.size == 0:
            return float(uB @ (self._H @ uB))
        if self._y is not y:
            yo = y[self._iO]
            self._c0, self._g2, self._y = (float(yo @ (self._Q_OO @ yo)), 2.0 * (self._Gt @ yo), y)
        return self._c0 + float(uB @ (self._g2 + self._H @ uB + self._Hc @ uB))
