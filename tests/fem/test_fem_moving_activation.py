"""Capacitor and supplementary-inductor activation with the armature moving
(fem.dynamics.run_moving with fem.moving_drive), against the fixed-armature FEM
(fem.activation.run_activation) and the lumped table coil in replay."""

from pathlib import Path

import numpy as np
import pytest

from cosim.fem_case import build, load_case, simulate
from cosim.lumped.coil import CoilParams
from cosim.lumped.coil_table import load_table_law
from cosim.lumped.eddy_cells import NO_EDDY
from cosim.lumped.replay_activation import replay_activation
from cosim.results import read_results
from cosim.validate_profiles import PROFILES, STORED_COLUMNS, load_profile_case, stored_path
from fem.activation import Circuit, run_activation
from fem.dynamics import run_moving

REPO = Path(__file__).resolve().parents[2]
CASE = REPO / "data" / "fem" / "cases" / "default.toml"
RECOVERY = REPO / "data" / "fem" / "cases" / "recovery.toml"
COARSE = ["mesh.h_core=2e-3", "mesh.h_air=1.6e-2", "mesh.h_skin=2.5e-4", "materials.armature=laminated"]
H = 2e-4


@pytest.fixture(scope="module")
def coarse():
    return build(load_case(CASE, COARSE))[1]


@pytest.mark.parametrize(
    "kw",
    [
        dict(activation="capacitor", V_up=95.0, C=200e-6, V_C0=20.0),
        dict(activation="inductor", L_s=0.1, i_2=0.5, junction="energy", R_s=5.0),
    ],
    ids=["capacitor", "inductor-energy"],
)
def test_held_moving_armature_is_the_fixed_armature_activation(coarse, kw):
    # oracle: a second implementation of the same scheme. Held for the whole run, the
    # moving step (circuit unknowns eliminated into a Thevenin pair, the band solver) is
    # run_activation's monolithic implicit step on (A, i, v_C): equal to rounding.
    # Measured 6e-11 of the current's range; bound 1e-8 (sparse LU vs Schur rounding).
    c = Circuit(t_activate=0.006, **kw)
    n = 60
    fixed = run_activation(coarse, 54.5, c, H, n)
    held = run_moving(coarse, 0.0, 54.5, 0.0, lambda t: 0.0, 1.6, H, n, hold_until=1.0, circuit=c)
    i = fixed.columns["i"]
    assert np.abs(held.columns["i"] - i).max() < 1e-8 * np.ptp(i)
    assert np.abs(held.columns["v_C"] - fixed.columns["v_C"]).max() < 1e-8 * 95.0
    assert held.t_act == pytest.approx(0.006) and held.spark == pytest.approx(fixed.spark, abs=1e-12)
    assert held.books()["rel_mismatch"] == pytest.approx(fixed.books()["rel_mismatch"], abs=1e-8)


def test_moving_capacitor_against_the_lumped_replay_and_its_books():
    # the held-out profile's own FEM (laminated, shipped mesh, 150 steps of 0.2 ms):
    # the 16 N separation from 100 um, the circuit joined at 12 ms, back to contact
    prof = PROFILES["recovery_cap_12ms"]
    fr = simulate(load_profile_case(prof, "laminated"))
    t, tab = fr.time, fr.table
    # oracle 1: the lumped table coil (tables_linear.csv, the same linear materials and
    # mesh) along the FEM's x(t) with the same circuit (cosim.lumped.replay_activation,
    # Radau at rtol 1e-9). Laminated, sigma = 0: the FEM is the table's psi(x, i), so the
    # current agrees to 1 % of its range (the required bound); measured 9e-5 of the range
    # (BDF2's 0.2 ms step and the table's interpolation in x; the inductor profiles 5e-5
    # flux, 1.3e-4 energy, docs/validation.md).
    case = load_profile_case(prof, "laminated")
    c = case["coil"]
    law = load_table_law(REPO / "data" / "fem" / "tables_linear.csv")
    coil = CoilParams(c["N"], c["A_eq"], c["l"], c["x0"], c["R_c"], c["m"], NO_EDDY, law)
    lum = replay_activation(coil, t, tab["x"], case["circuit"], 0.012, v=tab["v"])
    i = tab["i"]
    assert np.abs(lum["i"] - i).max() < 0.01 * np.ptp(i)
    assert 0.012 < t[np.argmax(tab["x"])] < 0.025 and tab["x"][-1] == 0.0  # recovered
    # oracle 2: the energy books from the supply (V_source i): ohmic, external, eddy,
    # magnetic, the work on the armature, the capacitor's or inductor's energy, the
    # junction's loss, within 1 % of E_supply (measured 0.43 %; the inductor profiles
    # -0.18 % flux, -0.35 % energy)
    b = fr.res.books()
    assert abs(b["rel_mismatch"]) < 0.01, b
    assert b["E_mech"] > 0.1 * b["E_supply"] and b["dE_C"] > 0 and b["spark"] == 0.0
    # the stored curve is this run (the fast twin of the regeneration)
    old = read_results(stored_path(prof, "laminated"))
    for k in STORED_COLUMNS:
        assert np.abs(tab[k] - old[k]).max() <= 1e-6 * max(np.ptp(old[k]), 1e-30), k


@pytest.mark.parametrize(
    "lines, sets, words",
    [
        (['activation = "capacitor"', "C = 0.0"], [], "circuit.C"),
        (['activation = "inductor"', "L_s = -0.1"], [], "circuit.L_s"),
        (['activation = "inductor"', 'junction = "magic"'], [], "circuit.junction"),
        (['activation = "capacitor"', 'suppression = "diode"'], [], "circuit.suppression"),
        (['activation = "inductor"'], ["coil.L_end=1e-3"], "coil.L_end"),
        (['activation = "capacitor"'], ["materials.armature_model=bh"], "materials.armature_model"),
    ],
)
def test_bad_circuit_keys_in_a_moving_case_exit_2(cli, tmp_path, lines, sets, words):
    # the recovery case (solver.motion, t_activate = 12 ms) with its [circuit] changed:
    # exit 2, one line naming the file, the key, the value and what is allowed
    text = RECOVERY.read_text().replace('activation = "direct"', "\n".join(lines))
    case = tmp_path / "bad_case.toml"
    case.write_text(text)
    over = [a for s in sets for a in ("--set", s)]
    code, _, err = cli("fem", "run", case, "--out", tmp_path / "bad", *over)
    line = err.strip()
    assert code == 2 and words in line and len(line.splitlines()) == 1, err
    assert "bad_case.toml" in line and ("expected" in line or "'none'" in line or "'linear'" in line), line
