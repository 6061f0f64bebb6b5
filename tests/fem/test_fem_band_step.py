"""The moving step's band solver against direct sparse solves of the moved system."""

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import splu, spsolve

import fem.dynamics as dyn
from fem.build import MaterialSpec, build_problem
from fem.geometry import EcoreGeometry
from fem.mesh import MeshSpec
from fem.motion import single_thread_blas
from fem.timeloop import circuit_mass

N, R_C, Z_X, V, M = 870, 54.5, 500.0, 12.0, 1.58
COARSE = MeshSpec(h_core=2e-3, h_air=1.6e-2, h_skin=1.5e-4)


def _moved_system(x: float, alpha: float, R: float):
    """The field-circuit matrix ``alpha Mx + K + circuit(R)`` assembled afresh on the mesh
    at the opening ``x`` (no gap band, no Schur complement: the oracle)."""
    P = build_problem(EcoreGeometry(x=x), N, MaterialSpec(armature="solid"), COARSE)
    f = P.free
    nf = f.size
    K = sp.bmat([[P.stiffness()[f][:, f], None], [None, sp.csr_matrix([[R]])]], format="csr")
    coup = sp.lil_matrix((nf + 1, nf + 1))
    coup[:nf, nf] = -P.c[f][:, None]
    return (alpha * circuit_mass(P, 0.0) + K + coup.tocsr()).tocsc()


@pytest.fixture(scope="module")
def lock():
    """The coarse lock (solid armature) at the opening 0.1 mm and its moving step."""
    P = build_problem(EcoreGeometry(x=1e-4), N, MaterialSpec(armature="solid"), COARSE)
    bs = dyn._BandStep(P, R_C, 0.0)
    with single_thread_blas():  # as run_moving: small dense work, one thread
        bs.solver(1.5 / 2e-4, R_C + Z_X)
    return P, bs


def test_band_solve_equals_a_sparse_solve_of_the_reassembled_moved_system(lock):
    P, bs = lock
    alpha, R = 1.5 / 2e-4, R_C + Z_X
    S, qf, qy = bs.solver(alpha, R)
    g_ref, x0 = bs.band.g_ref, P.tm.geometry.x0
    # a step's right-hand side: the conductors' rows and the circuit row (rhs_rows)
    b = np.zeros(bs.nf + 1)
    b[bs.keep] = np.random.default_rng(3).normal(size=bs.keep.size)
    y = S.prepare(b)
    # a factorised gap, a gap next to it (Neumann series from that factorisation, as the
    # corrector pass of a step) and one far apart (a new factorisation)
    for x in (3e-4, 3e-4 * (1 + 1e-9), 2e-3):
        ref = spsolve(_moved_system(x, alpha, R), b)
        u = S.recover(y, S.band_solution((x0 + x) / g_ref, b, y))
        # to rounding: the condition number of the system (~1e9 with the circuit row)
        # times the double precision, relative to the largest entry
        assert np.abs(u - ref).max() <= 1e-10 * np.abs(ref).max()
    assert S.neumann_terms > 0 and S.factorizations == 2
    assert S._modes is not None  # factorised in the band's modes along X
    # without the band the mesh falls apart in the core side, whose right-hand side is
    # the circuit row alone (stored response), and the armature side (its own LU)
    assert sorted(kind for _, kind, _ in S._parts.parts) == ["dense", "lu"]


def test_parts_solve_equals_one_solve_of_the_whole_system_without_the_band(lock):
    P, bs = lock
    S = bs.solver(1.5 / 2e-4, R_C + Z_X)[0]
    whole = dyn.BandSolver(S.S_fixed, S.S1, S.S2, S.band, grid=S.grid)  # no rhs_rows
    rng = np.random.default_rng(5)
    for rows in (bs.keep, np.array([bs.nf])):  # a step's rows; the circuit row alone
        b = np.zeros(bs.nf + 1)
        b[rows] = rng.normal(size=rows.size)
        y, ref = S.prepare(b), whole.prepare(b)
        # two factorisations of the same matrix: rounding times its condition number
        # (~1e9 with the circuit row), relative to the largest entry
        assert np.abs(y - ref).max() <= 1e-10 * np.abs(ref).max()


class _Direct:
    """The band solver's interface with a sparse LU of the whole system per gap: the
    moving loop run with it is the oracle of the Schur complement's loop."""

    def __init__(self, S_fixed, S1, S2, band, grid=None, rhs_rows=None):
        self.S0, self.S1, self.S2 = S_fixed.tocsc(), S1.tocsc(), S2.tocsc()
        self._cache: tuple = (None, None)

    def prepare(self, b):
        return None

    def band_solution(self, s, b, y):
        if self._cache[0] != s:
            self._cache = (s, splu((self.S0 + s * self.S1 + self.S2 / s).tocsc()))
        return self._cache[1].solve(b)

    def recover(self, y, u, idx=None):
        return u.copy() if idx is None else u[idx]

    def functional(self, w, y, u):
        return float(w @ u)

    def rows(self, idx):
        return None

    def quadratic(self, Q):
        return lambda y, u: float(u @ (Q @ u))


def test_moving_loop_equals_the_loop_with_a_direct_solve_per_gap(monkeypatch):
    # 100 N against the 65 N stand-by holding force: the armature leaves at once, every
    # step at two new gaps (the predictor factorises, the corrector sums the series)
    P = build_problem(EcoreGeometry(), N, MaterialSpec(armature="solid"), COARSE)
    args = (P, lambda t: V, R_C, Z_X, lambda t: 100.0, M, 2e-4, 12)
    a = dyn.run_moving(*args, initial="standby", snapshot_every=5)
    monkeypatch.setattr(dyn, "BandSolver", _Direct)
    b = dyn.run_moving(*args, initial="standby", snapshot_every=5)
    assert a.columns["x"][-1] > 1e-5
    for k, col in a.columns.items():
        # rounding of two different solution paths, amplified over 12 steps: 1e-9 of
        # the column's largest value (a wrong band update differs at 1e-3 and more)
        assert np.abs(col - b.columns[k]).max() <= 1e-9 * np.abs(b.columns[k]).max() + 1e-300, k
    for j, snap in a.snapshots.items():
        assert np.abs(snap[1] - b.snapshots[j][1]).max() <= 1e-9 * np.abs(b.snapshots[j][1]).max()


def test_band_products_in_band_and_in_modal_unknowns(lock):
    """The Neumann series' product ``d1 S1_BB + d2 S2_BB``: on the joint pattern (one
    product per term) and, in the band's modes along X, per mode; both the products
    ``d1 S1_BB @ v + d2 S2_BB @ v`` of the band matrices."""
    S = lock[1].solver(1.5 / 2e-4, R_C + Z_X)[0]
    M = S._modes
    assert M is not None  # the lock's band is a tensor grid: factorised in its modes
    rng = np.random.default_rng(7)
    v, vh = rng.normal(size=S._B.size), rng.normal(size=(M.ny, M.nx))
    w = M.from_modes(vh)  # (Phi (x) I) vh in band positions
    for s in (0.9, 2.7):
        d1, d2 = s - 1.0, 1.0 / s - 1.0
        ref = d1 * (S._S1B @ v) + d2 * (S._S2B @ v)
        ref_h = M.to_modes(d1 * (S._S1B @ w) + d2 * (S._S2B @ w))
        # the same sums in another order: rounding of the largest entry
        assert np.allclose(S._dC(d1, d2) @ vh, ref_h, rtol=1e-13, atol=1e-13 * np.abs(ref_h).max())
        S._modes = None
        try:
            assert np.allclose(S._dC(d1, d2) @ v, ref, rtol=1e-14, atol=1e-14 * np.abs(ref).max())
        finally:
            S._modes = M


def _tensor_band(nx=12, ny=5, seed=2):
    """A band grid (nonuniform columns, ``ny`` rows) with bilinear-element matrices
    ``S1 = Kx (x) My``, ``S2 = Mx (x) Ky`` and a fixed part ``C0`` (SPD) on its two
    boundary rows only; positions shuffled (as a mesh numbers its nodes)."""
    rng = np.random.default_rng(seed)
    dx = rng.uniform(0.5, 2.0, nx - 1)
    Kx, Mx = np.zeros((nx, nx)), np.zeros((nx, nx))
    for i, d in enumerate(dx):
        Kx[i : i + 2, i : i + 2] += np.array([[1, -1], [-1, 1]]) / d
        Mx[i : i + 2, i : i + 2] += d / 6 * np.array([[2, 1], [1, 2]])
    My = np.diag(np.r_[1.0, np.full(ny - 2, 2.0), 1.0]) + 0.5 * (np.eye(ny, k=1) + np.eye(ny, k=-1))
    Ky = np.diag(np.r_[1.0, np.full(ny - 2, 2.0), 1.0]) - (np.eye(ny, k=1) + np.eye(ny, k=-1))
    order = rng.permutation(nx * ny)  # band position of Kronecker index (ix, iy)
    P = sp.csr_matrix((np.ones(nx * ny), (order, np.arange(nx * ny))))
    S1, S2 = P @ sp.csr_matrix(np.kron(Kx, My)) @ P.T, P @ sp.csr_matrix(np.kron(Mx, Ky)) @ P.T
    ix, iy = np.divmod(np.arange(nx * ny), ny)
    grid = (np.empty(nx * ny, int), np.empty(nx * ny, int))
    grid[0][order], grid[1][order] = ix, iy
    J = np.flatnonzero((grid[1] == 0) | (grid[1] == ny - 1))
    G = rng.normal(size=(J.size, J.size))
    C0 = np.zeros((nx * ny, nx * ny))
    C0[np.ix_(J, J)] = G @ G.T + J.size * np.eye(J.size)
    return C0, S1.tocsr(), S2.tocsr(), grid


def test_band_modes_solve_equals_the_dense_solve_with_interior_rows():
    from fem.band_modes import BandModes

    C0, S1, S2, grid = _tensor_band()
    M = BandModes.build(C0, S1, S2, grid)
    assert M is not None and M.n_in == 3
    r = np.random.default_rng(5).normal(size=C0.shape[0])
    for s in (0.3, 1.0, 4.0):
        C = C0 + s * S1.toarray() + S2.toarray() / s
        ref = np.linalg.solve(C, r)
        z = M.from_modes(M.solve(M.factor(s), M.to_modes(r)))
        # rounding: condition number of C (~1e3) times the double precision
        assert np.abs(z - ref).max() <= 1e-12 * np.abs(ref).max()
    # not a tensor grid (one entry off), or a fixed part inside the band: not used
    S1b = S1.tolil()
    S1b[0, 0] *= 1.001
    assert BandModes.build(C0, S1b.tocsr(), S2, grid) is None
    inner = np.flatnonzero(grid[1] == 2)[0]
    C0b = C0.copy()
    C0b[inner, inner] = 1.0
    assert BandModes.build(C0b, S1, S2, grid) is None


def test_band_solver_falls_back_to_the_whole_band_when_the_modes_fail():
    """An indefinite fixed part on the band's boundary: the modal Cholesky fails, the
    solver continues on the whole band (LU) and still solves the system exactly."""
    from fem.motion import BandSolver

    C0, S1, S2, grid = _tensor_band(nx=12, ny=4)
    nb, no = C0.shape[0], 30
    rng = np.random.default_rng(9)
    J = np.flatnonzero((grid[1] == 0) | (grid[1] == grid[1].max()))
    A = rng.normal(size=(no, no))
    S = np.zeros((no + nb, no + nb))
    S[:no, :no] = A @ A.T + no * np.eye(no)
    S[no + J, no + J] = -50.0  # fixed part on the boundary rows: indefinite
    cpl = rng.normal(size=(no, J.size))
    S[:no, no + J], S[no + J, :no] = cpl, cpl.T
    band = no + np.arange(nb)
    Z = sp.csr_matrix((no, no))
    S1f, S2f = sp.block_diag([Z, S1]).tocsr(), sp.block_diag([Z, S2]).tocsr()
    bs = BandSolver(sp.csr_matrix(S), S1f, S2f, band, grid=grid)
    assert bs._modes is not None
    rhs = rng.normal(size=no + nb)
    s = 1.3
    u = bs.solve(s, rhs)
    assert bs._modes is None and bs._cache[1] == "lu"
    ref = spsolve((sp.csr_matrix(S) + s * S1f + S2f / s).tocsc(), rhs)
    assert np.abs(u - ref).max() <= 1e-10 * np.abs(ref).max()
