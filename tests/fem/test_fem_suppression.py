"""Suppression element across the coil (freewheel diode / clamp) in the FEM."""

from functools import cache
from pathlib import Path

import numpy as np
import pytest

from cosim.fem_case import build, load_case, simulate
from fem.dynamics import run_moving
from fem.statics import solve_static

REPO = Path(__file__).resolve().parents[2]
COARSE = ["mesh.h_core=2e-3", "mesh.h_air=1.6e-2", "mesh.h_skin=2.5e-4"]


def test_freewheel_decay_against_the_rl_law():
    # laminated lock held at contact, the supply opened at t0 (12 V / 500 ohm -> 0 V /
    # 1 Mohm): the diode carries the coil current, R_c i + L di/dt = -V_f, so
    # i = (i0 + V_f/R_c) exp(-(t - t0) R_c / L) - V_f/R_c with the FEM's own L
    _, P = build(
        load_case(REPO / "data" / "fem" / "cases" / "default.toml", COARSE + ["materials.armature=laminated"])
    )
    i0, R_c, V_f, t0, h = 12.0 / 554.5, 54.5, 0.7, 0.01, 5e-4
    L = solve_static(P, i0).L
    r = run_moving(
        P,
        lambda t: 12.0 if t <= t0 + 1e-12 else 0.0,
        R_c,
        lambda t: 500.0 if t <= t0 + 1e-12 else 1e6,
        lambda t: 0.0,
        1.6,
        h,
        100,
        hold_until=1.0,
        clamp=V_f,
    )
    c, t = r.columns, r.time
    on = t > t0 + 1e-12
    ia = np.where(on, (i0 + V_f / R_c) * np.exp(-(t - t0) * R_c / L) - V_f / R_c, i0)
    # second order after the Euler restart at the switch: 3.4e-6 of i0 at 0.5 ms
    assert np.max(np.abs(c["i"] - ia)) < 2e-5 * i0
    assert np.allclose(c["V_sens"][on], -V_f, rtol=0, atol=1e-12)  # held at the drop
    # the energy the diode absorbs, V_f int i_d dt (right-point rule as the books)
    E_d = V_f * np.sum(h * (ia - V_f / 1e6)[on])
    hh = np.diff(t)
    assert np.sum(hh * c["P_supp"][1:]) == pytest.approx(E_d, rel=2e-5)
    # the books: supply = source resistor + diode + coil terminals; coil terminals =
    # ohmic + change of magnetic energy (0.8 % at this step; of |E_in| = 0.9 mJ)
    E_s, E_x = np.sum(hh * c["P_supply"][1:]), np.sum(hh * c["P_ext"][1:])
    E_in = r.energy_balance()["E_in"]
    assert E_s == pytest.approx(E_x + np.sum(hh * c["P_supp"][1:]) + E_in, rel=1e-9)
    assert abs(r.energy_balance()["rel_mismatch"]) < 0.01


SEP_FAST = COARSE + [
    "mesh.skin_time=4e-3",
    "run.stop_time=0.026",
    "solver.step=4e-4",
    "run.output_interval=4e-4",
]


@cache
def _free_separation():
    return simulate(load_case(REPO / "data" / "fem" / "cases" / "separation.toml", SEP_FAST)).table["V_sens"]


@pytest.mark.parametrize("sup, floor", [("diode", -0.7), ("clamp", -3.0)])
def test_separation_voltage_held_at_the_clamp(sup, floor):
    base = SEP_FAST
    sep = REPO / "data" / "fem" / "cases" / "separation.toml"
    free = _free_separation()
    fr = simulate(load_case(sep, base + [f"circuit.suppression={sup}", "circuit.V_clamp=3.0"]))
    V = fr.table["V_sens"]
    assert free.min() < -5.0  # without: -8.5 V (Table 5.2 case)
    assert V.min() >= floor - 1e-9 and V.min() == pytest.approx(floor, abs=1e-9)
    E_supp = float(np.sum(np.diff(fr.time) * fr.table["P_supp"][1:]))
    assert E_supp > 0 and fr.res.columns["P_supp"].min() >= 0


@pytest.mark.parametrize(
    "setting, key",
    [
        (["circuit.suppression=zener"], "circuit.suppression"),
        (["circuit.V_f=-0.7"], "circuit.V_f"),
        (["circuit.suppression=diode", "materials.armature_model=bh"], "circuit.suppression"),
    ],
)
def test_bad_suppression_exits_2(cli, tmp_path, setting, key):
    case = REPO / "data" / "fem" / "cases" / "separation.toml"
    code, _, err = cli(
        "fem", "run", case, "--out", tmp_path / "b", *[a for s in setting for a in ("--set", s)]
    )
    assert code == 2 and key in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("sup, V_s", [("diode", 0.7), ("clamp", 3.0)])
def test_lumped_reference_holds_the_clamp_and_books_it(sup, V_s, separation_1100):
    # the lumped engine: the 16 N separation from contact through 1100 ohm, coil with
    # the FEM's stand-by inductance; the element turns on when V_sens reaches -V_s
    from cosim.reference import simulate as lumped
    from cosim.scenario import load_scenario

    sets = separation_1100  # tests/conftest.py; the clamp voltage set below
    sc = REPO / "data" / "scenarios" / "activation_capacitor.toml"
    free = lumped(load_scenario(sc, sets))
    r = lumped(load_scenario(sc, sets + [f"circuit.suppression={sup}", f"circuit.V_clamp={V_s}"]))
    assert free.columns["V_sens"].min() < -10.0  # -13.8 V without
    assert r.columns["V_sens"].min() == pytest.approx(-V_s, abs=1e-9)
    assert any(e == "clamp on" for _, e in r.events)
    s = r.summary
    # the books close with the element's energy in them (Radau at rtol 1e-10)
    assert s["E_suppression"] > 0 and abs(s["energy_residual"]) < 1e-9 * s["E_supply"]


@pytest.mark.slow
def test_full_size_separation_held_at_the_diode():
    # the curated separation (default mesh, 60 ms) with the freewheel diode
    fr = simulate(
        load_case(REPO / "data" / "fem" / "cases" / "separation.toml", ["circuit.suppression=diode"])
    )
    V = fr.table["V_sens"]
    assert V.min() == pytest.approx(-0.7, abs=1e-9)
    assert abs(fr.res.energy_balance()["rel_mismatch"]) < 0.01
