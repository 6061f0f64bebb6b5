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
    b = np.random.default_rng(3).normal(size=bs.nf + 1)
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


class _Direct:
    """The band solver's interface with a sparse LU of the whole system per gap: the
    moving loop run with it is the oracle of the Schur complement's loop."""

    def __init__(self, S_fixed, S1, S2, band):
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


def test_neumann_product_is_the_two_band_products(lock):
    """One product on the joint pattern per term equals ``d1 S1_BB @ v + d2 S2_BB @ v``."""
    S = lock[1].solver(1.5 / 2e-4, R_C + Z_X)[0]
    v = np.random.default_rng(7).normal(size=S._B.size)
    for s in (0.9, 2.7):
        d1, d2 = s - 1.0, 1.0 / s - 1.0
        ref = d1 * (S._S1B @ v) + d2 * (S._S2B @ v)
        # the same sums in another order: rounding of the largest entry
        assert np.allclose(S._dC(d1, d2) @ v, ref, rtol=1e-14, atol=1e-14 * np.abs(ref).max())
