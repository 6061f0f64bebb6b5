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
    # E_supply = int V_sup i dt; the books close to 1 % of it (measured 0.63 % over 24
    # ms, 0.31 % at half the step: the first-order error of the power quadrature that
    # the linear moving step shows too)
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
