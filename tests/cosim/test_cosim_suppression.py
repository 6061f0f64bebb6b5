"""The suppression element in the co-simulation (circuit V_s -> coil V_s) against the
monolithic reference, and the co-simulation's energy books with it."""

from functools import cache
from pathlib import Path

import numpy as np
import pytest

from cosim.master import cosimulate, fmu_paths
from cosim.reference import simulate
from cosim.scenario import load_scenario

DATA = Path(__file__).parents[2] / "data" / "scenarios"
# the 16 N separation from contact through 1100 ohm: the fixture separation_1100
# (tests/conftest.py)


@cache
def _pair(fmu_dir, sets):
    sc = load_scenario(DATA / "activation_capacitor.toml", list(sets))
    return simulate(sc), cosimulate(sc, fmu_paths(fmu_dir))


@pytest.mark.parametrize("sup, V_s", [("diode", 0.7), ("clamp", 3.0)])
def test_cosim_holds_the_clamp_like_the_reference(fmu_dir, separation_1100, sup, V_s):
    ref, co = _pair(fmu_dir, tuple(separation_1100 + [f"circuit.suppression={sup}"]))
    c = co.columns
    assert np.allclose(co.time, ref.time, rtol=0, atol=1e-12)
    on = c["coil.clamp"] > 0.5
    assert on.sum() > 20  # rows while the element conducts (49 ms diode, 36 ms clamp)
    assert np.allclose(c["coil.V_sens"][on], -V_s, rtol=0, atol=1e-12)
    assert c["coil.V_sens"].min() == pytest.approx(-V_s, abs=1e-12)
    # The element switches inside the coil FMU's integration (a state event of its
    # solver), and in this case the circuit's outputs (V_th, R_th, V_s) are constant, so
    # the communication step leaves only the load coupling: F_ex follows its Taylor
    # polynomial over each step of H = 1e-4 s. Measured: 7e-12 A (of 0.1 A) and 2e-9 V
    # (diode), 1e-11 A and 1.1e-8 V (clamp), the same as without the element (1.3e-11 A,
    # 1.4e-8 V), and no larger at H = 2e-4 s (benchmarks/cosim_suppression.py); the
    # bounds hold 100 times that.
    assert np.max(np.abs(c["coil.i"] - ref.columns["i"])) < 1e-9 * np.max(ref.columns["i"])
    assert np.max(np.abs(c["coil.V_sens"] - ref.columns["V_sens"])) < 1e-6
    E, E_ref = co.summary["E_suppression"], ref.summary["E_suppression"]
    assert E > 0 and E == pytest.approx(E_ref, rel=1e-9)
    # the circuit books the supply with the drive's charge q_s, not the coil's
    assert co.summary["E_supply"] == pytest.approx(ref.summary["E_supply"], rel=1e-9)
    P_ref = ref.columns["P_supply"]
    assert np.max(np.abs(c["circuit.P_supply"] - P_ref)) < 1e-9 * np.max(P_ref)


@pytest.mark.parametrize("sup", ["diode", "clamp"])
def test_cosim_energy_books_close_with_the_element(fmu_dir, separation_1100, sup):
    ref, co = _pair(fmu_dir, tuple(separation_1100 + [f"circuit.suppression={sup}"]))
    s = co.summary
    # supply = ohmic + eddy + magnetic + work on the armature + junction + element: the
    # coil integrates each with its state (rtol 1e-9), the circuit books V_sup q_s
    assert s["E_suppression"] > 0.15 * s["E_supply"]  # 21 % (diode), 38 % (clamp)
    assert abs(s["energy_residual"]) < 1e-9 * s["E_supply"]
    for k in ("E_ohm", "W_mech"):
        assert s[k] == pytest.approx(ref.summary[k], rel=1e-8), k


def test_activation_turns_the_conducting_diode_off(fmu_dir, separation_1100):
    # the diode conducts from 11.1 ms; activation (95 V) at 12 ms lifts V_th - R_th i above
    # -V_f at once: both engines open the element at that instant (the reference at its
    # mode change, the coil FMU at the communication point), and the lock is held
    sets = [s for s in separation_1100 if not s.startswith(("circuit.activation", "run.output"))]
    sets += [
        "circuit.activation=direct",
        "circuit.t_trigger=0.012",
        "circuit.R_on=1.0",
        "run.output_interval=1e-4",
        "circuit.suppression=diode",
    ]
    ref, co = _pair(fmu_dir, tuple(sets))
    kinds = [e for _, e in ref.events]
    assert "clamp on" in kinds and kinds.index("clamp off") > kinds.index("activation")
    c = co.columns
    on = c["coil.clamp"] > 0.5
    assert on.any() and not on[co.time >= 0.012 - 1e-12].any()
    s, sr = co.summary, ref.summary
    assert s["held"] and sr["held"]
    assert s["E_suppression"] == pytest.approx(sr["E_suppression"], rel=1e-8)
    assert np.max(np.abs(c["coil.i"] - ref.columns["i"])) < 1e-9 * np.max(ref.columns["i"])
    assert abs(s["energy_residual"]) < 1e-9 * s["E_supply"]


def test_selfsense_run_takes_the_diode(cli, fmu_dir, separation_1100, tmp_path):
    # the command takes circuit.suppression now (it refused it before the coil FMU had V_s)
    import json

    sets = [a for s in separation_1100 + ["circuit.suppression=diode"] for a in ("--set", s)]
    out_dir = tmp_path / "r"
    sc = DATA / "activation_capacitor.toml"
    code, out, err = cli("run", sc, *sets, "--fmus", fmu_dir, "--out", out_dir, "--no-plot")
    assert code == 0, err
    s = json.loads((out_dir / "summary.json").read_text())
    _, co = _pair(fmu_dir, tuple(separation_1100 + ["circuit.suppression=diode"]))
    assert s["E_suppression"] == co.summary["E_suppression"] > 0 and "E_suppression" in out
