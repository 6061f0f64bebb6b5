"""The 2.5-D option (fem.end_effects): plate end-effect factor and end-turn inductance."""

import math
from pathlib import Path

import numpy as np
import pytest

from cosim.fem_case import build, load_case, simulate
from fem.dynamics import run_moving
from fem.end_effects import end_turn_inductance, plate_end_factor, rectangle_inductance
from fem.geometry import EcoreGeometry
from fem.materials import MU0
from fem.statics import solve_static

REPO = Path(__file__).resolve().parents[2]
CASE = REPO / "data" / "fem" / "cases" / "default.toml"
COARSE = ["mesh.h_core=2e-3", "mesh.h_air=1.6e-2", "mesh.h_skin=2.5e-4", "materials.armature=laminated"]


@pytest.mark.parametrize("W, D", [(0.06, 0.2), (0.05, 0.05), (0.2, 0.06)])
def test_plate_factor_against_a_poisson_solve(W, D):
    # an independent solution: lap psi = -1 on the plate, psi = 0 on its edges, loss ~
    # int psi; the planar model's strip of width W has int psi = W^3 D / 12 (Q2
    # elements, 48 x 48: the integral to 1e-5)
    from skfem import (
        Basis,
        BilinearForm,
        ElementQuad2,
        Functional,
        LinearForm,
        MeshQuad,
        asm,
        condense,
        solve,
    )
    from skfem.helpers import dot, grad

    m = MeshQuad.init_tensor(np.linspace(0, W, 49), np.linspace(0, D, 49))
    b = Basis(m, ElementQuad2())
    K = asm(BilinearForm(lambda u, v, w: dot(grad(u), grad(v))), b)
    f = asm(LinearForm(lambda v, w: v), b)
    psi = solve(*condense(K, f, D=b.get_dofs()))
    integral = asm(Functional(lambda w: w["p"]), b, p=b.interpolate(psi))
    assert plate_end_factor(W, D) == pytest.approx(integral / (W**3 * D / 12), rel=1e-4)


def test_end_turn_formula_limits():
    # Grover's square loop, L = (2 mu0 s / pi)(ln(s/g) - 0.774), and a long rectangle
    # whose end part tends to a constant (its change falls as a^2 / b)
    s, g = 0.1, 1e-3
    assert rectangle_inductance(s, s, g) == pytest.approx(
        2 * MU0 * s / math.pi * (math.log(s / g) - 0.7741), rel=1e-4
    )
    end = [
        rectangle_inductance(0.03, b, 7.6e-3) - MU0 / math.pi * b * math.log(0.03 / 7.6e-3)
        for b in (200.0, 2000.0)
    ]
    assert end[0] == pytest.approx(end[1], rel=5e-3)
    assert 2.0e-4 < end_turn_inductance(EcoreGeometry(), 870) < 3.0e-4  # 0.26 mH


@pytest.mark.parametrize("moving", [False, True])
def test_series_end_inductance_sets_the_rl_time_constant(moving):
    # laminated lock held at contact, switch-on from zero through 500 ohm with a 20 H
    # L_end (a deliberately large value): i = I (1 - exp(-t R / (L + L_end)))
    c = load_case(
        CASE,
        COARSE
        + [
            "coil.L_end=20.0",
            "run.initial=zero",
            "run.stop_time=0.1",
            "solver.step=5e-4",
            "run.output_interval=5e-4",
            "solver.t_activate=-1.0",
        ],
    )
    _, P = build(c)
    L = solve_static(P, 0.02).L
    R, I = 554.5, 12.0 / 554.5
    if moving:
        res = run_moving(
            P,
            lambda t: 12.0,
            54.5,
            500.0,
            lambda t: 0.0,
            1.6,
            5e-4,
            200,
            initial="zero",
            hold_until=1.0,
            L_end=20.0,
        )
        t, i, eb = res.time, res.columns["i"], res.energy_balance()
    else:
        fr = simulate(c)
        t, i, eb = fr.time, fr.table["i"], fr.res.energy_balance()
    exact = I * (1 - np.exp(-t * R / (L + 20.0)))
    # BDF2 at h / tau = 6.7e-3 (1e-3 of I: its error, with the Euler start step)
    assert np.max(np.abs(i - exact)) < 1e-3 * I
    assert abs(eb["rel_mismatch"]) < 0.01  # L_end i^2 / 2 is in W_mag


def test_end_effect_factor_on_the_conductivities():
    from cosim.fem_case import to_fem

    a = to_fem(load_case(CASE, COARSE + ["materials.armature=solid", "materials.core=solid"]))
    b = to_fem(
        load_case(
            CASE, COARSE + ["materials.armature=solid", "materials.core=solid", "materials.end_effect=true"]
        )
    )
    k = plate_end_factor(0.06, 0.2)  # the E's full width, the depth
    assert b.armature.sigma == pytest.approx(k * a.armature.sigma, rel=1e-12)
    assert b.core.sigma == pytest.approx(k * a.core.sigma, rel=1e-12)
    assert k == pytest.approx(0.811, abs=5e-4)


@pytest.mark.parametrize(
    "setting, key",
    [
        (["coil.L_end=-1.0"], "coil.L_end"),
        (["coil.L_end=5.0", "solver.motion=true", "materials.core_model=bh"], "coil.L_end"),
        (["materials.end_effect=maybe"], "materials.end_effect"),
    ],
)
def test_bad_2p5d_keys_exit_2(cli, tmp_path, setting, key):
    code, _, err = cli(
        "fem", "run", CASE, "--out", tmp_path / "b", *[a for s in setting for a in ("--set", s)]
    )
    assert code == 2 and key in err and len(err.strip().splitlines()) == 1
