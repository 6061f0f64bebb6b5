"""Armature motion: exact gap-band matrices, Schur solver, mechanics, energy with work."""

import functools

import numpy as np
import pytest

from fem.build import MaterialSpec, build_problem
from fem.dynamics import run_moving
from fem.geometry import EcoreGeometry
from fem.mesh import MeshSpec
from fem.motion import BandSolver, GapBand, moved_points
from fem.statics import eggshell_matrix, solve_static
from fem.transient import run_transient

N, R_C, Z_X, V, M = 870, 54.5, 500.0, 12.0, 1.58
COARSE = MeshSpec(h_core=2e-3, h_air=1.6e-2, h_skin=1.5e-4)


@pytest.mark.parametrize("x", [0.0, 3e-4, 2e-3])
def test_gap_band_matrices_equal_reassembly(x):
    P = build_problem(EcoreGeometry(x=1e-4), N, spec=COARSE)
    band = GapBand(P)
    P2 = build_problem(EcoreGeometry(x=x), N, spec=COARSE)
    g = P2.tm.geometry.gap
    K2, Q2 = P2.stiffness(), eggshell_matrix(P2)
    # exact for rectangles: agreement to rounding (1e-12 of the largest entry)
    assert abs(band.K(g) - K2).max() < 1e-12 * abs(K2).max()
    assert abs(band.Q(g) - Q2).max() < 1e-12 * abs(Q2).max()
    assert np.abs(moved_points(P, g) - P2.tm.mesh.p).max() < 1e-15
    A = solve_static(P2, 0.05).A
    assert band.force(A, g) == pytest.approx(solve_static(P2, 0.05).f_egg, rel=1e-10)


def test_band_solver_equals_sparse_solve():
    import scipy.sparse as sp
    from scipy.sparse.linalg import spsolve

    rng = np.random.default_rng(1)
    n, band = 60, np.arange(20, 26)
    S = sp.random(n, n, density=0.1, random_state=2) + 10 * sp.eye(n)
    d1 = sp.lil_matrix((n, n))
    d2 = sp.lil_matrix((n, n))
    for a in band:
        for b in band:
            d1[a, b], d2[a, b] = rng.normal(), rng.normal()
    bs = BandSolver(S.tocsr(), d1.tocsr(), d2.tocsr(), band)
    rhs = rng.normal(size=n)
    for s in (0.5, 1.0, 3.0):
        ref = spsolve((S + s * d1 + d2 / s).tocsc(), rhs)
        assert np.allclose(bs.solve(s, rhs), ref, rtol=1e-10, atol=1e-12)
        # the shared gap-independent part and the partial back-substitution of the
        # predictor pass give the same numbers
        y = bs.prepare(rhs)
        assert np.allclose(bs.solve(s, rhs, y), ref, rtol=1e-10, atol=1e-12)
        idx = np.array([0, 21, 25, 40, 59])  # inside and outside the band
        assert np.allclose(bs.solve_at(s, rhs, y, idx), ref[idx], rtol=1e-10, atol=1e-12)


def test_no_force_means_no_motion_and_the_fixed_solution():
    P = build_problem(EcoreGeometry(), N, MaterialSpec(armature="solid"), COARSE)
    a = run_moving(P, lambda t: V, R_C, Z_X, lambda t: 0.0, M, 5e-4, 60, initial="zero")
    b = run_transient(P, lambda t: V, R_C, Z_X, 5e-4, 60, initial="zero")
    assert a.columns["x"].max() == 0.0
    assert np.allclose(a.columns["i"], b.columns["i"], rtol=1e-10, atol=1e-14)


def test_free_flight_without_current():
    # no current, no field: x = x_init + F t^2 / (2 m), exact for the trapezoidal rule
    P = build_problem(EcoreGeometry(x=1e-4), N, MaterialSpec(armature="laminated"), COARSE)
    h, n, F = 1e-4, 100, 10.0
    r = run_moving(P, lambda t: 0.0, R_C, Z_X, lambda t: F, M, h, n, initial="zero")
    t = r.time
    assert r.columns["x"] == pytest.approx(1e-4 + F / (2 * M) * t**2, rel=1e-9)
    # pushed into the pole face: contact, stays at x = 0
    r = run_moving(P, lambda t: 0.0, R_C, Z_X, lambda t: -F, M, h, n, initial="zero")
    assert r.columns["x"][-1] == 0.0 and r.columns["v"][-1] == 0.0


@pytest.mark.parametrize("armature", ["laminated", "solid"])
def test_pull_off_energy_balance(armature):
    # 100 N against the 65 N stand-by holding force: the armature leaves the pole face
    P = build_problem(EcoreGeometry(), N, MaterialSpec(armature=armature), COARSE)
    r = run_moving(
        P, lambda t: V, R_C, Z_X, lambda t: 100.0 if t > 1e-3 else 0.0, M, 2e-4, 100, initial="standby"
    )
    c, dt = r.columns, np.diff(r.time)
    assert c["x"][5] == 0.0 and c["x"][-1] > 5e-3  # held, then pulled off
    E_in = np.sum(dt * (c["V_sens"] * c["i"])[1:])
    E_mech = np.sum(dt * c["P_mech"][1:])
    E_out = np.sum(dt * (c["P_ohm"] + c["P_eddy"])[1:]) + c["W_mag"][-1] - c["W_mag"][0] + E_mech
    # terminal energy = losses + field energy change + work of the magnetic force, to 1 %
    # of the largest term (the mechanical work)
    assert abs(E_in - E_out) < 0.01 * abs(E_mech)
    # the opening induces a negative swing of the sensing voltage (self-sensing)
    assert c["V_sens"].min() < c["V_sens"][0] - 1.0


@functools.cache
def _fem_inductance_tables():
    """``L(x)`` (H) and the unit-current force ``f_u(x)`` (N/A^2) of the laminated armature
    from FEM statics on the coarse mesh (cubic splines in log-log)."""
    from scipy.interpolate import CubicSpline

    ms = MaterialSpec(armature="laminated")
    x0 = EcoreGeometry().x0
    xs = np.concatenate([[0.0], np.geomspace(1e-6, 2e-2, 30)])
    tab = [solve_static(build_problem(EcoreGeometry(x=x), N, ms, COARSE), 1.0) for x in xs]
    lg = np.log(xs + x0)
    sL = CubicSpline(lg, np.log([r.L for r in tab]))
    sF = CubicSpline(lg, np.log([r.f_egg for r in tab]))
    L = lambda x: np.exp(sL(np.log(x + x0)))  # noqa: E731
    f_u = lambda x: np.exp(sF(np.log(x + x0)))  # noqa: E731
    return L, f_u


def _lumped_ode(F_ex, V_th, T, t_jump=None):
    """The laminated FEM's exact lumped twin (dense solution of (psi, x, v)): psi = L(x) i,
    d psi/dt = V_th(t) - R i, m x'' = F_ex - f_u(x) i^2, with contact at x = 0; integrated
    piecewise across a jump of the drive at ``t_jump``."""
    from scipy.integrate import solve_ivp

    L, f_u = _fem_inductance_tables()
    R = R_C + Z_X

    def rhs(t, y):
        psi, x, v = y
        x = max(x, 0.0)
        i = psi / L(x)
        a = (F_ex(t) - f_u(x) * i * i) / M
        if x <= 0 and a <= 0 and v <= 0:
            a, v = 0.0, 0.0
        return [V_th(t) - R * i, v, a]

    kw = dict(max_step=1e-5, rtol=1e-10, atol=1e-13, dense_output=True)
    edges = [0.0, T] if t_jump is None else [0.0, t_jump, T]
    y, parts = [L(0.0) * V_th(0.0) / R, 0.0, 0.0], []
    for a, b in zip(edges[:-1], edges[1:]):
        parts.append(solve_ivp(rhs, (a, b), y, **kw))
        y = parts[-1].y[:, -1]
    return lambda t: np.where(t <= edges[1], parts[0].sol(t), parts[-1].sol(t)), L


def test_laminated_motion_matches_lumped_ode_with_fem_inductance():
    """Laminated armature (no eddy currents): the FEM is exactly the ODE
    psi = L(x) i, d psi/dt = V - R i, m x'' = F_ex - f_u(x) i^2, with L and the unit-current
    force f_u tabulated from FEM statics. The moving solver must converge to it at second
    order in the time step."""
    F_ex = lambda t: 100.0 if t > 1e-3 else 0.0  # noqa: E731
    T = 0.01
    sol, _ = _lumped_ode(F_ex, lambda t: V, T)
    P = build_problem(EcoreGeometry(), N, MaterialSpec(armature="laminated"), COARSE)
    hs = np.array([2e-4, 1e-4, 5e-5])
    err = []
    for h in hs:
        r = run_moving(P, lambda t: V, R_C, Z_X, F_ex, M, float(h), int(round(T / h)), initial="standby")
        y = sol(r.time)
        err.append(np.abs(r.columns["x"] - y[1]).max() / y[1].max())
    assert err[1] < 1e-3  # 0.1 % of the travel at 0.1 ms
    assert 1.7 < np.polyfit(np.log(hs), np.log(err), 1)[0] < 2.3


def test_motion_stays_second_order_across_a_drive_jump_under_a_ramped_load():
    """The held-out profiles' two first-order traps (docs/validation.md, "Step-converged
    profiles"): a ramped F_ex (the mechanics took F_ex at the step's end) and a jump of the
    drive during the flight (BDF2 across the kink of the current). Before the fix the
    errors of x and i halved with the step (order 1); now order 2 (measured 2.0, 2.0)."""
    F_ex = lambda t: max(0.0, 5e4 * (t - 1e-3))  # noqa: E731  (50 N/ms, off contact near 2.3 ms)
    V_th = lambda t: 24.0 if t > 4e-3 + 1e-12 else V  # noqa: E731  (the supply doubled at 4 ms)
    T = 6e-3
    sol, L = _lumped_ode(F_ex, V_th, T, t_jump=4e-3)
    P = build_problem(EcoreGeometry(), N, MaterialSpec(armature="laminated"), COARSE)
    hs = np.array([1e-4, 5e-5, 2.5e-5])  # (at 2e-4 the release, off the grid, blurs it)
    ex, ei = [], []
    for h in hs:
        r = run_moving(P, V_th, R_C, Z_X, F_ex, M, float(h), int(round(T / h)), initial="standby")
        y = sol(r.time)
        i_ode = y[0] / np.array([L(max(x, 0.0)) for x in y[1]])
        ex.append(np.abs(r.columns["x"] - y[1]).max() / y[1].max())
        ei.append(np.abs(r.columns["i"] - i_ode).max() / np.ptp(i_ode))
    # order from three steps (a first-order error gives 1.0 +- 0.2)
    assert 1.7 < np.polyfit(np.log(hs), np.log(ex), 1)[0] < 2.3
    assert 1.7 < np.polyfit(np.log(hs), np.log(ei), 1)[0] < 2.3


def test_hold_until_keeps_the_opening_then_releases():
    P = build_problem(EcoreGeometry(x=1e-4), N, MaterialSpec(armature="laminated"), COARSE)
    r = run_moving(
        P,
        lambda t: V,
        R_C,
        Z_X,
        lambda t: 16.0 if t > 2e-3 else 0.0,
        M,
        2e-4,
        50,
        initial="standby",
        hold_until=2e-3,
    )
    held = r.time <= 2e-3
    assert np.all(r.columns["x"][held] == 1e-4)
    # 16 N exceeds f_m = 11.4 N at the 112.6 um gap: the armature separates
    assert r.columns["x"][-1] > 1.2e-4


def test_moved_field_B_in_the_gap_band():
    from fem.fields import element_B

    P = build_problem(EcoreGeometry(x=1e-4), N, spec=COARSE)
    P2 = build_problem(EcoreGeometry(x=3e-4), N, spec=COARSE)
    A = solve_static(P2, 0.05).A
    # the reference mesh with the field of the moved one: B corrected in the band
    assert np.allclose(element_B(P, A, 3e-4), P2.element_B(A), rtol=1e-9, atol=1e-12)


def _spd_band_problem(n=80, band=None, seed=3):
    """Symmetric positive definite S_fixed and positive semidefinite band terms (the
    structure of the lock's system, where the Neumann series of BandSolver converges)."""
    import scipy.sparse as sp

    band = np.arange(30, 42) if band is None else band
    rng = np.random.default_rng(seed)
    A = sp.random(n, n, density=0.08, random_state=seed)
    S = (A @ A.T + sp.eye(n)).tocsr()
    nb = band.size
    G1, G2 = rng.normal(size=(nb, nb)), rng.normal(size=(nb, nb))
    D1, D2 = sp.lil_matrix((n, n)), sp.lil_matrix((n, n))
    D1[np.ix_(band, band)] = G1 @ G1.T
    D2[np.ix_(band, band)] = G2 @ G2.T
    return S, D1.tocsr(), D2.tocsr(), rng


def test_band_solver_neumann_series_near_a_factorised_gap():
    from scipy.sparse.linalg import spsolve

    band = np.arange(30, 42)
    S, D1, D2, rng = _spd_band_problem(band=band)
    bs = BandSolver(S, D1, D2, band, kmax=8)
    assert bs.symmetric
    rhs = rng.normal(size=S.shape[0])
    bs.solve(2.0, rhs)  # factorises at s = 2
    f0 = bs.factorizations
    for s in (2.0 * (1 + 1e-5), 2.0 * (1 - 3e-3)):
        ref = spsolve((S + s * D1 + D2 / s).tocsc(), rhs)
        y = bs.prepare(rhs)
        # the series, not a new factorisation, and the sparse solution to rounding
        assert np.allclose(bs.solve(s, rhs, y), ref, rtol=1e-12, atol=1e-13)
        # the corrector case: another gap with the same y (the band rhs solve reused)
        s2 = s * (1 + 1e-7)
        ref2 = spsolve((S + s2 * D1 + D2 / s2).tocsc(), rhs)
        assert np.allclose(bs.solve(s2, rhs, y), ref2, rtol=1e-12, atol=1e-13)
    assert bs.factorizations == f0 and bs.neumann_terms > 0
    bs.solve(3.0, rhs)  # far: factorised again
    assert bs.factorizations == f0 + 1


def test_band_quadratic_form_equals_the_recovered_solution():
    import scipy.sparse as sp

    band = np.arange(30, 42)
    S, D1, D2, rng = _spd_band_problem(band=band)
    n = S.shape[0]
    bs = BandSolver(S, D1, D2, band)
    Q = sp.random(n, n, density=0.05, random_state=5).tocsr()  # not symmetric
    Qb = sp.lil_matrix((n, n))
    Qb[np.ix_(band[:4], band[2:6])] = rng.normal(size=(4, 4))  # band-only support
    rhs = rng.normal(size=n)
    y = bs.prepare(rhs)
    for Qm in (Q, Qb.tocsr()):
        q = bs.quadratic(Qm)
        for s in (0.7, 1.9):
            u = bs.solve(s, rhs, y)
            val = float(u @ (Qm @ u))
            assert q(y, bs.band_solution(s, rhs, y)) == pytest.approx(val, rel=1e-11, abs=1e-12)
            w = rng.normal(size=n)
            assert bs.functional(w, y, bs.band_solution(s, rhs, y)) == pytest.approx(
                float(w @ u), rel=1e-11, abs=1e-12
            )


def test_low_rank_rows_are_exact_to_rounding():
    from fem.motion import _LowRank

    rng = np.random.default_rng(7)
    A = rng.normal(size=(300, 6)) @ rng.normal(size=(6, 80))  # rank 6
    lr = _LowRank(A)
    assert lr.L is not None and lr.L.shape[1] == 6
    v = rng.normal(size=80)
    assert np.allclose(lr @ v, A @ v, rtol=1e-13, atol=1e-12 * np.abs(A @ v).max())
    full = _LowRank(rng.normal(size=(40, 30)))  # full rank: kept dense
    assert full.A is not None


def test_moving_outputs_equal_the_direct_formulas_at_snapshots():
    """The per-step outputs come from the kept unknowns and the quadratic forms of the band
    solution (W_mag from the field equation); at the snapshot steps the whole field is
    stored: the direct formulas on it must give the same numbers."""
    P = build_problem(EcoreGeometry(), N, MaterialSpec(armature="solid"), COARSE)
    band = GapBand(P)
    r = run_moving(
        P,
        lambda t: V,
        R_C,
        Z_X,
        lambda t: 100.0 if t > 1e-3 else 0.0,
        M,
        2e-4,
        60,
        initial="standby",
        snapshot_every=7,
    )
    c = r.columns
    x0 = P.tm.geometry.x0
    assert sorted(r.snapshots) == [0] + list(range(7, 60, 7)) + [60]
    moved = 0
    for j, (t, A, Ad, x) in r.snapshots.items():
        assert t == pytest.approx(r.time[j]) and x == c["x"][j]
        moved += x > 0
        W = band.energy(A, x0 + x)
        assert c["W_mag"][j] == pytest.approx(W, rel=1e-9)
        assert c["f_m"][j] == pytest.approx(band.force(A, x0 + x), rel=1e-9)
        assert c["psi"][j] == pytest.approx(P.psi(A), rel=1e-12)
        assert c["P_eddy"][j] == pytest.approx(P.eddy_power(Ad), rel=1e-9, abs=1e-12)
    assert moved >= 5


def test_band_cholesky_in_place_equals_cho_factor_and_falls_back_to_lu_if_indefinite():
    import scipy.linalg as sl
    from scipy.sparse.linalg import spsolve

    band = np.arange(30, 42)
    S, D1, D2, rng = _spd_band_problem(band=band)
    bs = BandSolver(S, D1, D2, band)
    rhs = rng.normal(size=S.shape[0])
    for s in (0.8, 2.5):  # two factorisations into the same work array
        u = bs.solve(s, rhs)
        assert bs._cache[1] == "chol"
        C = bs._C0.copy()
        C.flat[bs._flat] += s * bs._v1 + bs._v2 / s
        # the same LAPACK call as cho_factor: the same factor, bit for bit
        ref = sl.cho_factor(C, lower=True)[0]
        assert np.array_equal(np.tril(bs._cache[2][0]), np.tril(ref))
        assert np.allclose(u, spsolve((S + s * D1 + D2 / s).tocsc(), rhs), rtol=1e-12, atol=1e-13)
    # symmetric but indefinite band terms: Cholesky fails, LU solves it
    bi = BandSolver(S, -40.0 * D1, D2, band)
    assert bi.symmetric
    s = 3.0
    u = bi.solve(s, rhs)
    assert bi._cache[1] == "lu"
    assert np.allclose(u, spsolve((S - 40.0 * s * D1 + D2 / s).tocsc(), rhs), rtol=1e-10, atol=1e-11)


def test_matvec_is_bitwise_the_sparse_product():
    import scipy.sparse as sp

    from fem.motion import _MatVec

    A = sp.random(50, 70, density=0.1, random_state=4).tocsr()
    x = np.random.default_rng(4).normal(size=140)
    mv = _MatVec(A)
    assert np.array_equal(mv @ x[::2], A @ x[::2])  # strided input too
    assert np.array_equal(mv @ x[:70], A @ x[:70])
