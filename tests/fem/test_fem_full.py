"""Full-size default case (slow): the numbers docs/fem.md reports."""

import json
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
CASE = REPO / "data" / "fem" / "cases" / "default.toml"


@pytest.mark.slow
def test_default_static_standby_force_and_inductance(cli, tmp_path):
    code, text, err = cli(
        "fem",
        "static",
        CASE,
        "--out",
        tmp_path,
        "--set",
        "static.openings=[0.0, 1e-5, 1e-4, 2e-4]",
        "--set",
        "static.currents=[0.0216, 0.1]",
    )
    assert code == 0, err
    s = json.loads((tmp_path / "summary.json").read_text())
    # the FEM core reproduces Table 6.1's l within 5 % and hence Table 5.3's L_c = 20 H
    assert s["l_eff_smallest_opening_m"] == pytest.approx(6.11e-5, rel=0.05)
    assert s["L_standby_x_H"] == pytest.approx(20.0, rel=0.06)
    # stand-by holding force at contact: far above the 16 N load of Table 5.2
    assert 50 < s["f_m_standby_x_N"] < 80
    d = np.loadtxt(tmp_path / "static.csv", delimiter=",", skiprows=1)
    f100 = d[(d[:, 0] == 0) & (d[:, 1] == 0.1), 5][0]
    assert f100 == pytest.approx(1400, rel=0.05)  # "1400 N at 100 mA" (6.3.2)
    assert s["max_rel_diff_eggshell_vs_virtual_work"] < 0.01


@pytest.mark.slow
@pytest.mark.parametrize("armature", ["laminated", "solid"])
def test_default_run_energy_balance(cli, tmp_path, armature):
    code, _, err = cli("fem", "run", CASE, "--out", tmp_path, "--set", f"materials.armature={armature}")
    assert code == 0, err
    s = json.loads((tmp_path / "summary.json").read_text())
    assert abs(s["energy_rel_mismatch"]) < 0.01
    if armature == "laminated":  # current rise = static L / R: i(5 tau) within 2 % of i_inf
        tau = s["tau_static_s"]
        from cosim.results import read_results

        r = read_results(tmp_path / "results.csv")
        i_inf = 12.0 / 554.5
        ia = i_inf * (1 - np.exp(-r["time"] / tau))
        assert np.max(abs(r["i"] - ia)) < 0.02 * i_inf


@pytest.mark.slow
def test_separation_case_solid_vs_laminated(cli, tmp_path):
    from cosim.results import read_results

    case = REPO / "data" / "fem" / "cases" / "separation.toml"
    swing = {}
    for arm in ("laminated", "solid"):
        code, _, err = cli("fem", "run", case, "--out", tmp_path / arm, "--set", f"materials.armature={arm}")
        assert code == 0, err
        r = read_results(tmp_path / arm / "results.csv")
        s = json.loads((tmp_path / arm / "summary.json").read_text())
        assert s["energy_balance_ok"] and r["x"][-1] > 5e-3
        swing[arm] = r["V_sens"][0] - r["V_sens"].min()
    # eddy currents reduce the sensing-voltage swing (docs/fem.md: by about 7 % here)
    assert 0.8 * swing["laminated"] < swing["solid"] < 0.99 * swing["laminated"]


@pytest.mark.slow
def test_curated_static_table_is_reproduced(cli, tmp_path):
    # data/fem/static_default.csv was written by `selfsense fem static` on the default case;
    # a change of the solver that moves any entry by more than 1e-6 must be deliberate
    code, _, err = cli("fem", "static", CASE, "--out", tmp_path)
    assert code == 0, err
    new = np.loadtxt(tmp_path / "static.csv", delimiter=",", skiprows=1)
    ref = np.loadtxt(REPO / "data" / "fem" / "static_default.csv", delimiter=",", skiprows=1)
    assert new.shape == ref.shape
    assert np.allclose(new, ref, rtol=1e-6, atol=0.0)
