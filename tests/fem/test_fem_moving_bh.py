"""Moving armature with B-H materials (fem.dynamics_bh): Newton per step on the gap band."""

import math
from pathlib import Path

import numpy as np
import pytest

from cosim.fem_case import build, load_case, simulate
from fem.dynamics import run_moving
from fem.dynamics_bh import BandNewton, run_moving_bh
from fem.motion import GapBand

REPO = Path(__file__).resolve().parents[2]
SEP = REPO / "data" / "fem" / "cases" / "separation.toml"
COARSE = ["mesh.h_core=2e-3", "mesh.h_air=1.6e-2", "mesh.h_skin=2.5e-4", "mesh.skin_time=4e-3"]
BH = ["materials.core_model=bh", "materials.armature_model=bh"]


def _drive(t_load=0.002):
    return (lambda t: 12.0), 54.5, 500.0, (lambda t: 16.0 if t > t_load else 0.0)


def test_newton_step_on_linear_materials_is_the_band_solver():
    # a second implementation of the moving step: with linear materials Newton takes
    # one iteration per solve and must reproduce fem.dynamics' Schur/band solver
    # (1e-8: both solve the same discrete equations; the Schur complement and the
    # Neumann series of the band solver agree with a direct LU to rounding)
    _, P = build(load_case(SEP, COARSE + ["materials.armature=solid"]))
    V, R_c, R, F = _drive()
    a = run_moving(P, V, R_c, R, F, 1.6, 4e-4, 40, hold_until=0.002)
    b = run_moving_bh(P, V, R_c, R, F, 1.6, 4e-4, 40, hold_until=0.002)
    assert a.columns["x"][-1] > 1e-5  # it moved
    for k in ("i", "V_sens", "psi", "f_m", "x", "P_eddy", "W_mag"):
        assert np.allclose(b.columns[k], a.columns[k], rtol=1e-8, atol=1e-8 * np.abs(a.columns[k]).max()), k
    assert b.columns["newton_it"][1:].max() == 1


@pytest.mark.parametrize("V", [12.0, 95.0])
def test_newton_converges_quadratically(V):
    # from A = 0 to the field of a 1 ms Euler step at V (95 V: into saturation); the
    # observed order log(r_k+1/r_k) / log(r_k/r_k-1) of the last iterate above the
    # rounding floor (measured 2-5e-13; 1e-12 here) is >= 1.7 and rising (a frozen
    # Jacobian would give about 1)
    _, P = build(load_case(SEP, COARSE + BH + ["geometry.x=0.0"]))
    nw = BandNewton(P, GapBand(P, nonlinear=True), 54.5, tol=1e-12)
    b = np.zeros(nw.nf + 1)
    b[-1] = V
    u, r = nw.solve(np.zeros(nw.nf + 1), 1e3, b, 1.0, 54.5)
    above = [x for x in r if x > 1e-12]
    assert len(r) <= 8 and len(above) >= 4
    q = [
        math.log(above[k + 1] / above[k]) / math.log(above[k] / above[k - 1])
        for k in range(1, len(above) - 1)
    ]
    assert q[-1] >= 1.7 and q[-1] > q[0], (r, q)
    assert u[-1] > 0


def test_moving_bh_energy_balance_and_newton_iterations():
    fr = simulate(
        load_case(
            SEP,
            COARSE
            + BH
            + [
                "run.stop_time=0.016",
                "solver.step=4e-4",
                "run.output_interval=4e-4",
                "load.t_start=0.0016",
                "solver.hold_until=0.0016",
            ],
        )
    )
    res = fr.res
    c = res.columns
    assert c["x"][-1] > 1e-4  # it separated
    eb = res.energy_balance()
    # E_supply = int V_sup i dt; the books close to 1 % of it (measured 0.42 % over these
    # 16 ms, 0.89 % over 24 ms, the same to four digits with newton="full": the
    # first-order error of the power quadrature that the linear moving step shows too)
    E_supply = float(np.sum(np.diff(res.time) * 12.0 * c["i"][1:]))
    mismatch = eb["rel_mismatch"] * max(abs(eb["E_in"]), abs(eb["E_mech"]))
    assert abs(mismatch) < 0.01 * E_supply
    # Newton iterations recorded per step: the held stand-by needs none, motion >= 1
    assert c["newton_it"][1:5].max() == 0 and c["newton_it"][-10:].min() >= 1
    assert len(res.residuals) == res.time.size - 1
    assert max(h[-1] for h in res.residuals) <= 1e-10


def test_cli_runs_moving_bh(cli, tmp_path):
    import json

    out = tmp_path / "bh"
    args = [
        a
        for s in COARSE
        + BH
        + [
            "run.stop_time=0.0024",
            "solver.step=4e-4",
            "run.output_interval=4e-4",
            "load.t_start=0.0",
            "solver.hold_until=0.0",
        ]
        for a in ("--set", s)
    ]
    code, _, err = cli("fem", "run", SEP, "--out", out, *args)
    assert code == 0, err
    s = json.loads((out / "summary.json").read_text())
    assert s["motion"] and s["x_max_m"] > 1.0e-4 and s["newton_iterations"] >= 6
    # the frozen tangent: taken at the first step and for BDF2's coefficient, then reused
    assert s["core"] == "laminated" and 1 <= s["factorizations"] <= 3


@pytest.mark.slow
def test_moving_bh_full_size_energy_and_newton():
    # the curated separation on the default mesh, both materials on their B-H curves,
    # 30 ms at the curated 0.2 ms step (coarse twin: the energy test above)
    fr = simulate(load_case(SEP, BH + ["run.stop_time=0.03"]))
    res, c = fr.res, fr.res.columns
    E_supply = float(np.sum(np.diff(res.time) * 12.0 * c["i"][1:]))
    eb = res.energy_balance()
    mismatch = eb["rel_mismatch"] * max(abs(eb["E_in"]), abs(eb["E_mech"]))
    assert abs(mismatch) < 0.01 * E_supply
    assert c["x"][-1] > 1e-4 and c["newton_it"][-20:].min() >= 1
    assert max(h[-1] for h in res.residuals) <= 1e-10


def _zero_start(V, ratio):
    """A BandChord and a BandNewton from A = 0 into a 1 ms Euler step at V (gap ratio 1)."""
    from fem.band_chord import BandChord

    _, P = build(load_case(SEP, COARSE + BH + ["geometry.x=0.0"]))
    band = GapBand(P, nonlinear=True)
    ch = BandChord(P, band, 54.5, tol=1e-12, ratio=ratio)
    nw = BandNewton(P, band, 54.5, tol=1e-12)
    b = np.zeros(nw.nf + 1)
    b[-1] = V
    ch.start(np.zeros(nw.nf + 1), 1e3, b, 1.0, 54.5)
    return ch, nw, b


def test_chord_solver_refactorised_every_iteration_is_newton():
    # ratio 0: the tangent re-taken at every iterate, so BandChord's iteration (band
    # solver, numpy B-H assembly, residual d(u_k+1) - d(u_k)) is Newton's method: its
    # residuals are those of BandNewton (exact Jacobian, one sparse LU per iteration:
    # an independent implementation) to 1e-3 of each (rounding of residuals down to
    # 1e-12), quadratic, and its solution's whole residual, evaluated from scratch, is
    # below the tolerance
    ch, nw, b = _zero_start(95.0, ratio=0.0)
    uk, hist, kinds = ch.solve(1e3, b, 1.0, 54.5)
    u_ref, r_ref = nw.solve(np.zeros(nw.nf + 1), 1e3, b, 1.0, 54.5)
    assert set(kinds) == {"N"} and ch.factorizations == len(kinds)
    above = [k for k, r in enumerate(r_ref) if r > 1e-11]
    assert len(above) >= 4
    assert np.allclose(np.array(hist)[above], np.array(r_ref)[above], rtol=1e-3, atol=0)
    # observed order of the last iterate above the rounding floor (1e-12, as the
    # BandNewton test above): >= 1.7 (a frozen tangent gives about 1)
    top = [r for r in hist if r > 1e-12]
    q = [math.log(top[k + 1] / top[k]) / math.log(top[k] / top[k - 1]) for k in range(1, len(top) - 1)]
    assert q[-1] >= 1.7, (hist, q)
    u = ch.whole()
    assert np.linalg.norm(ch.residual(u, 1e3, b, 1.0, 54.5)) <= 1e-12 * np.linalg.norm(b)
    assert np.abs(u - u_ref).max() <= 1e-9 * np.abs(u_ref).max()


@pytest.mark.parametrize("V", [12.0, 95.0])
def test_chord_iterations_contract_linearly_by_the_rule(V):
    # the default rule (ratio 0.3) from A = 0: the tangent is re-taken only after an
    # iteration that contracted less than 0.3 (the next one is then a Newton step); the
    # chord steps converge linearly: a constant rate (measured 0.077 at 12 V with the
    # tangent of A = 0, 0.040 at 95 V with the one re-taken in saturation: the last four
    # within 10 % of each other), so fewer tangents than iterations; the same solution
    # as Newton's (1e-9: both stop at a residual of 1e-12 of |b|)
    ch, nw, b = _zero_start(V, ratio=0.3)
    uk, hist, kinds = ch.solve(1e3, b, 1.0, 54.5)
    rates = [hist[k + 1] / hist[k] for k in range(len(kinds))]
    for k in range(len(kinds) - 1):
        assert (kinds[k + 1] == "N") == (rates[k] > 0.3), (kinds, rates)
    tail = rates[-4:]
    assert kinds[-4:] == ["c"] * 4 and max(tail) <= 0.3 and max(tail) <= 1.1 * min(tail), rates
    assert ch.factorizations < len(kinds) // 2
    u_ref, _ = nw.solve(np.zeros(nw.nf + 1), 1e3, b, 1.0, 54.5)
    u = ch.whole()
    assert np.linalg.norm(ch.residual(u, 1e3, b, 1.0, 54.5)) <= 1e-12 * np.linalg.norm(b)
    assert np.abs(u - u_ref).max() <= 1e-9 * np.abs(u_ref).max()


@pytest.fixture(scope="module")
def exact_loop():
    """The coarse B-H problem and its 20 steps by the exact-Jacobian loop."""
    _, P = build(load_case(SEP, COARSE + BH + ["materials.armature=solid"]))
    V, R_c, R, F = _drive()
    kw = dict(hold_until=0.002, snapshot_every=5, newton="full", newton_tol=1e-13)
    return P, run_moving_bh(P, V, R_c, R, F, 1.6, 4e-4, 20, **kw)


@pytest.mark.parametrize(
    "predictor, tol, bound", [("auto", 1e-13, 5e-9), ("solve", 1e-13, 5e-9), ("chord", 1e-10, 2e-7)]
)
def test_chord_loop_matches_the_exact_newton_loop(exact_loop, predictor, tol, bound):
    # the coarse 16 N separation, both materials on their B-H curves, 15 moving steps:
    # the frozen-tangent loop against the exact-Jacobian loop (newton_tol 1e-13). Every
    # pass iterated to 1e-13 ("auto", the default, and "solve"): the same solution,
    # measured 3e-12 (i), 2e-13 (x), 3e-11 (V_sens = 12 - 500 i), 9e-10 (P_eddy, from
    # dA/dt) of each column's largest value; the predictor pass always one chord
    # iteration and the last pass stopped at 1e-10 ("chord"): 1.4e-9 (x), 3.5e-8
    # (V_sens), 5.5e-8 (P_eddy) (the exact loop stopped at 1e-10 is off by 2e-9 in
    # P_eddy: the separation amplifies the stopping errors over the steps). Bounds: about
    # 4x the measured
    P, ref = exact_loop
    V, R_c, R, F = _drive()
    kw = dict(hold_until=0.002, snapshot_every=5, predictor=predictor, newton_tol=tol)
    new = run_moving_bh(P, V, R_c, R, F, 1.6, 4e-4, 20, **kw)
    assert ref.columns["x"][-1] > 2e-5  # it moved
    for k in ("i", "V_sens", "psi", "f_m", "x", "v", "P_eddy", "W_mag", "P_mech"):
        a, b = new.columns[k], ref.columns[k]
        assert np.abs(a - b).max() <= bound * np.abs(b).max(), (k, np.abs(a - b).max() / np.abs(b).max())
    assert new.factorizations <= 2 < ref.factorizations  # tangents: BDF2's (and Euler's)
    # the kept fields (recovered from the band solution at snapshot steps)
    assert sorted(new.snapshots) == sorted(ref.snapshots) == [0, 5, 10, 15, 20]
    dA_max = max(np.abs(snap[2]).max() for snap in ref.snapshots.values())
    for n, (t, A, dA, x) in new.snapshots.items():
        t0, A0, dA0, x0 = ref.snapshots[n]
        assert t == t0 and abs(x - x0) <= bound * abs(x0)
        assert np.abs(A - A0).max() <= bound * np.abs(A0).max()
        # dA/dt = alpha A - history takes differences of A's stopping error at 1/h:
        # measured 1.6e-9 (1e-13) and 1.1e-6 (1e-10) of the largest |dA/dt|
        err = np.abs(dA - dA0).max() / dA_max
        assert err <= 20 * bound, (n, err)
    assert max(h[-1] for h in new.residuals) <= tol
    assert len(new.kinds) == len(new.step_iterations) == 20


def test_auto_predictor_keeps_the_exact_loop_through_a_switch_on():
    # a harder run for the predictor: switch-on from A = 0 (core on its B-H curve), the
    # 16 N load at 2 ms, the drive switched from 12 V / 500 ohm to 95 V / 5 ohm at 4 ms.
    # With one chord iteration per predictor ("chord") the outputs move by up to 5e-6
    # (x, i; measured); "auto" redoes the steps whose predictor was not converged and
    # keeps the exact loop's results to the tolerance: measured 8e-10 of each column's
    # largest value (bound 1e-8; the exact loop at 1e-10 against 1e-13: 1.4e-10)
    _, P = build(load_case(SEP, COARSE + ["materials.core_model=bh"]))
    V = lambda t: 95.0 if t > 0.004 else 12.0  # noqa: E731
    R = lambda t: 5.0 if t > 0.004 else 500.0  # noqa: E731
    F = lambda t: 16.0 if t > 0.002 else 0.0  # noqa: E731
    kw = dict(initial="zero", hold_until=0.002)
    ref = run_moving_bh(P, V, 54.5, R, F, 1.6, 4e-4, 30, newton="full", newton_tol=1e-13, **kw)
    new = run_moving_bh(P, V, 54.5, R, F, 1.6, 4e-4, 30, **kw)
    assert ref.columns["x"][-1] > 1e-5
    for k in ("i", "V_sens", "psi", "f_m", "x", "v", "P_eddy", "W_mag"):
        a, b = new.columns[k], ref.columns[k]
        assert np.abs(a - b).max() <= 1e-8 * np.abs(b).max(), (k, np.abs(a - b).max() / np.abs(b).max())
    assert new.factorizations < ref.factorizations / 5
