"""Magnetostatics: inductance against the magnetic-circuit model, forces cross-checked."""

import numpy as np
import pytest

from fem.build import MaterialSpec, build_problem
from fem.geometry import EcoreGeometry
from fem.materials import MU0
from fem.mesh import MeshSpec
from fem.statics import solve_static

N, I_SB = 870, 0.0216  # Table 5.2 stand-by current, 12 V / 554.5 ohm
COARSE = MeshSpec(h_core=2e-3, h_air=1.6e-2, h_skin=1.5e-4)


def _lumped_L(gap, l):
    return MU0 * N**2 * 0.0016 / (l + gap)


def test_small_gap_inductance_approaches_magnetic_circuit():
    # effective length of the FEM core: l_eff = mu0 N^2 A_eq / L - g, nearly constant
    # for small gaps (fringing grows with the gap and lowers l_eff); at the smallest gaps
    # the FEM must follow mu0 N^2 A_eq / (l_eff + g) within 2 %.
    gaps = np.array([5e-6, 12.6e-6, 25e-6])
    L = [solve_static(build_problem(EcoreGeometry(x0=g), N, spec=COARSE), I_SB).L for g in gaps]
    l_eff = MU0 * N**2 * 0.0016 / np.array(L) - gaps
    assert np.ptp(l_eff) / l_eff.mean() < 0.02
    # with the documented core (linear mu_r 680, M940-100A's initial permeability)
    # l_eff lies within 10 % of Table 6.1's measured l = 6.11e-5 m
    assert l_eff[0] == pytest.approx(6.11e-5, rel=0.10)
    # fringing: at a 1 mm gap the FEM inductance exceeds the lumped one (reported, > 20 %)
    L1 = solve_static(build_problem(EcoreGeometry(x=1e-3), N, spec=COARSE), I_SB).L
    assert L1 > 1.2 * _lumped_L(1e-3 + 12.6e-6, l_eff[0])


@pytest.mark.parametrize("x", [0.0, 2e-4])
def test_force_eggshell_equals_virtual_work(x):
    g = EcoreGeometry(x=x + 2e-6)
    dg = 1e-6
    r = solve_static(build_problem(g, N, spec=COARSE), I_SB)
    wp = solve_static(build_problem(g.with_(x=g.x + dg), N, spec=COARSE), I_SB).W_co
    wm = solve_static(build_problem(g.with_(x=g.x - dg), N, spec=COARSE), I_SB).W_co
    f_vw = -(wp - wm) / (2 * dg)
    # two independent force evaluations agree to 1 % (discretisation of the stress)
    assert r.f_egg == pytest.approx(f_vw, rel=0.01)
    # linear materials: W = W_co = L i^2 / 2
    assert r.W == pytest.approx(0.5 * r.L * I_SB**2, rel=1e-9)


def test_nonlinear_static_newton_and_force():
    ms = MaterialSpec(core_model="bh", armature_model="bh")
    g = EcoreGeometry(x=5e-5)
    r = solve_static(build_problem(g, N, ms, COARSE), 0.22)  # nominal current
    assert 1 <= r.newton_iterations < 15
    dg = 1e-6
    wp = solve_static(build_problem(g.with_(x=g.x + dg), N, ms, COARSE), 0.22).W_co
    wm = solve_static(build_problem(g.with_(x=g.x - dg), N, ms, COARSE), 0.22).W_co
    assert r.f_egg == pytest.approx(-(wp - wm) / (2 * dg), rel=0.01)
    assert r.W_co > r.W  # saturating material: co-energy above energy


def test_mesh_convergence_of_L_and_F():
    g = EcoreGeometry()
    res = [solve_static(build_problem(g, N, spec=COARSE.refined(k)), I_SB) for k in range(3)]
    dL = [abs(res[k + 1].L - res[k].L) for k in range(2)]
    dF = [abs(res[k + 1].f_egg - res[k].f_egg) for k in range(2)]
    # successive changes shrink and the finest change is below 1 %
    assert dL[1] < dL[0] and dL[1] / res[2].L < 0.01
    assert dF[1] < dF[0] * 1.5 and dF[1] / res[2].f_egg < 0.01


def test_eggshell_quadratic_form_equals_direct_integral():
    from fem.statics import eggshell_force, eggshell_matrix

    P = build_problem(EcoreGeometry(x=1e-4), N, spec=COARSE)
    A = solve_static(P, I_SB).A
    Q = eggshell_matrix(P)
    assert A @ (Q @ A) == pytest.approx(eggshell_force(P, A), rel=1e-10)
    assert abs(Q - Q.T).max() < 1e-12 * abs(Q).max()
