"""Coupled field-circuit transients with the armature fixed."""

import numpy as np
import pytest

from fem.build import MaterialSpec, build_problem
from fem.geometry import EcoreGeometry
from fem.mesh import MeshSpec
from fem.statics import solve_static
from fem.transient import run_transient

N, R_C, Z_X, V = 870, 54.5, 500.0, 12.0
COARSE = MeshSpec(h_core=2e-3, h_air=1.6e-2, h_skin=1.5e-4)


def _switch_on(armature, scheme="bdf2", n=400, per_tau=100, model="linear"):
    ms = MaterialSpec(armature=armature, armature_model=model, core_model=model)
    P = build_problem(EcoreGeometry(), N, ms, COARSE)
    L = solve_static(P, V / (R_C + Z_X)).L
    tau = L / (R_C + Z_X)
    res = run_transient(P, lambda t: V, R_C, Z_X, tau / per_tau, n, scheme=scheme)
    return P, L, tau, res


def test_laminated_current_rise_matches_static_L():
    P, L, tau, res = _switch_on("laminated")
    i = res.columns["i"]
    i_inf = V / (R_C + Z_X)
    # time to reach 1 - 1/e of the final current is tau = L(x0) / R, within 2 %
    t63 = np.interp(1 - np.exp(-1), i / i_inf, res.time)
    assert t63 == pytest.approx(tau, rel=0.02)
    assert np.max(abs(i - i_inf * (1 - np.exp(-res.time / tau)))) < 0.02 * i_inf
    assert res.factorizations == 2  # one Euler start + one BDF2 matrix, reused


@pytest.mark.parametrize("armature", ["laminated", "partial", "solid"])
def test_energy_balance(armature):
    P, L, tau, res = _switch_on(armature)
    eb = res.energy_balance()
    # terminal energy = ohmic + eddy + change of magnetic energy, to 1 %
    assert abs(eb["rel_mismatch"]) < 0.01
    if armature == "laminated":
        assert eb["E_eddy"] == 0.0
    else:
        assert eb["E_eddy"] > 0.01 * eb["E_in"]


def test_solid_armature_delays_the_flux():
    _, L, tau, lam = _switch_on("laminated")
    _, _, _, sol = _switch_on("solid")
    k = np.searchsorted(lam.time, tau)
    # laminated: psi = L i at every instant; solid: eddy currents hold the flux back
    assert lam.columns["psi"][k] == pytest.approx(L * lam.columns["i"][k], rel=0.01)
    assert sol.columns["psi"][k] < 0.9 * L * sol.columns["i"][k]
    assert sol.columns["psi"][k] < 0.95 * lam.columns["psi"][k]
    assert sol.columns["P_eddy"][1:].max() > 0


def test_nonlinear_transient_energy_balance_and_newton():
    P, L, tau, res = _switch_on("solid", n=60, per_tau=20, model="bh")
    assert res.newton_iterations >= 60  # Newton ran every step
    assert abs(res.energy_balance()["rel_mismatch"]) < 0.01
