"""`selfsense run`: the files it writes, the energy report, Ctrl-C, bad input and
missing or broken FMUs (exit code 2 and one line)."""

import json
import shutil

import numpy as np
import pytest

from cosim.results import read_results
from cosim.thesis_data import DATA

UL = DATA / "scenarios" / "ul1034_35in.toml"
SHORT = ["--set", "run.stop_time=0.1"]


def test_run_writes_results_summary_plot(cli, fmu_dir, tmp_path):
    code, out, err = cli("run", UL, "--out", tmp_path / "r", "--fmus", fmu_dir, *SHORT)
    assert code == 0, err
    cols = read_results(tmp_path / "r" / "results.csv")
    assert list(cols)[0] == "time"
    assert all("." in k for k in list(cols)[1:])  # instance.variable
    assert {"coil.i", "coil.x", "coil.V_sens", "circuit.mode", "detector.alarm", "load.F_ex"} <= set(cols)
    assert cols["time"][-1] == pytest.approx(0.1)
    s = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert s["engine"] == "cosim" and s["t_detect"] == pytest.approx(0.089) and not s["interrupted"]
    e = s["energy"]
    # stand-by via Z_x = 189.5 ohm from 12.2 V: 50 mA; nominal 12.2/54.5 = 223.9 mA
    assert e["P_standby_Zx"] == pytest.approx(12.2 * 0.05, rel=1e-9)
    assert e["P_standby_measured"] == pytest.approx(e["P_standby_Zx"], rel=1e-9)
    assert e["saving_current_ratio_pct"] == pytest.approx(100 * (1 - 0.05 * 54.5 / 12.2), rel=1e-9)
    assert e["saving_regulated_pct"] == pytest.approx(100 * (1 - (0.05 * 54.5 / 12.2) ** 2), rel=1e-9)
    assert (tmp_path / "r" / "signals.png").stat().st_size > 1000
    assert "one activation" in out and "77.7 %" in out


def test_activation_energy_is_the_high_voltage_charge(fmu_dir):
    # direct activation draws V_up i from the supply: E_activation = V_up (q(t_safe) - q(t_act))
    from cosim.lock_params import circuit_params
    from cosim.lumped.energy import energy_report
    from cosim.master import cosimulate
    from cosim.scenario import load_scenario

    sc = load_scenario(DATA / "scenarios" / "lab_weights.toml", ["run.stop_time=0.16"])
    r = cosimulate(sc, fmu_dir)
    s = r.summary
    e = energy_report(
        circuit_params(sc["circuit"]),
        sc["coil"]["R_c"],
        r.time,
        r.columns["circuit.E_supply"],
        s["t_activate"],
        s["t_safe"],
    )
    q = np.interp([s["t_activate"], s["t_safe"]], r.time, r.columns["coil.q"])
    assert e["E_activation"] == pytest.approx(95.0 * (q[1] - q[0]), rel=1e-6)


def test_ctrl_c_leaves_complete_files(cli, fmu_dir, tmp_path, monkeypatch):
    from cosim import progress

    def interrupt(self, frac):
        if frac > 0.3:
            raise KeyboardInterrupt

    monkeypatch.setattr(progress.ProgressBar, "__call__", interrupt)
    code, out, err = cli("run", UL, "--out", tmp_path, "--fmus", fmu_dir, "--no-plot", *SHORT)
    assert code == 130
    s = json.loads((tmp_path / "summary.json").read_text())
    cols = read_results(tmp_path / "results.csv")
    assert s["interrupted"] and 0.03 < s["t_end"] < 0.1
    assert cols["time"][-1] <= s["t_end"] + 1e-12 and np.all(np.isfinite(cols["coil.i"]))
    assert not list(tmp_path.glob(".*.part"))


def test_ctrl_c_leaves_complete_files_of_the_reference(cli, tmp_path, monkeypatch):
    from cosim import progress

    def interrupt(self, frac):
        if frac > 0.3:
            raise KeyboardInterrupt

    monkeypatch.setattr(progress.ProgressBar, "__call__", interrupt)
    code, out, err = cli("reference", UL, "--out", tmp_path, "--no-plot", *SHORT)
    assert code == 130 and "interrupted" in out
    s = json.loads((tmp_path / "summary.json").read_text())
    cols = read_results(tmp_path / "results.csv")
    assert s["interrupted"] and 0.03 < s["t_end"] < 0.1
    assert cols["time"][-1] == pytest.approx(s["t_end"]) and np.all(np.isfinite(cols["i"]))
    assert not list(tmp_path.glob(".*.part"))


@pytest.mark.parametrize(
    "override, key",
    [
        ("cosim.step=-1", "cosim.step"),
        ("cosim.coupling=newton", "cosim.coupling"),
        ("cosim.step=3e-4", "cosim.step"),  # does not divide the output interval
        ("detector.M=9000", "detector.M"),  # beyond the detector FMU's window
    ],
)
def test_bad_input_is_one_line(cli, fmu_dir, tmp_path, override, key):
    code, out, err = cli("run", UL, "--out", tmp_path, "--fmus", fmu_dir, "--set", override)
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and key in err and "Traceback" not in err
    assert not (tmp_path / "results.csv").exists()


def test_missing_fmu_names_it_and_how_to_rebuild(cli, fmu_dir, tmp_path):
    d = tmp_path / "fmus"
    shutil.copytree(fmu_dir, d)
    (d / "detector.fmu").unlink()
    code, out, err = cli("run", UL, "--out", tmp_path / "o", "--fmus", d)
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "detector.fmu" in err and "missing" in err and "selfsense fmus build" in err


def test_broken_fmu_names_it_and_how_to_rebuild(cli, fmu_dir, tmp_path):
    d = tmp_path / "fmus"
    shutil.copytree(fmu_dir, d)
    (d / "coil.fmu").write_bytes(b"not a zip")
    code, out, err = cli("run", UL, "--out", tmp_path / "o", "--fmus", d)
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "coil.fmu" in err and "broken" in err and "selfsense fmus build" in err


def test_build_flag_builds_into_an_empty_folder(cli, tmp_path):
    code, out, err = cli(
        "run",
        DATA / "scenarios" / "detection_table_5_3.toml",
        "--out",
        tmp_path / "o",
        "--fmus",
        tmp_path / "fmus",
        "--build",
        "--no-plot",
        "--set",
        "run.stop_time=0.12",
    )
    assert code == 0, err
    assert (tmp_path / "fmus" / "coil.fmu").is_file()


def test_run_exports_ssp(cli, fmu_dir, tmp_path):
    code, out, err = cli(
        "run",
        UL,
        "--out",
        tmp_path / "o",
        "--fmus",
        fmu_dir,
        "--no-plot",
        "--ssp",
        tmp_path / "lock.ssp",
        "--set",
        "circuit.restore=current",
        *SHORT,
    )
    assert code == 0, err
    from fmpy.ssp.ssd import read_ssd

    assert read_ssd(str(tmp_path / "lock.ssp")).system.name == "lock"


def test_value_outside_an_fmu_range_is_refused_at_load(cli, fmu_dir, tmp_path):
    # coil.l takes the coil FMU's range (l > 0): refused before any FMU is loaded
    code, out, err = cli(
        "run", UL, "--out", tmp_path, "--fmus", fmu_dir, "--set", "coil.l=0", "--set", "coil.x0=1e-4"
    )
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "--set: coil.l = 0" in err and "a number > 0 (m)" in err and out == ""


def test_run_without_fmus_builds_once_into_the_user_cache_from_any_folder(cli, tmp_path, monkeypatch):
    from fmus.build import sources_digest

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    work = tmp_path / "elsewhere"
    work.mkdir()
    monkeypatch.chdir(work)  # no build/fmus here
    args = (
        "run",
        DATA / "scenarios" / "detection_table_5_3.toml",
        "--out",
        tmp_path / "o",
        "--no-plot",
        "--set",
        "run.stop_time=0.02",
    )
    code, out, err = cli(*args)
    assert code == 0, err
    folder = tmp_path / "cache" / "selfsense" / "fmus" / sources_digest()
    fmus = sorted(p.name for p in folder.glob("*.fmu"))
    assert fmus == ["circuit.fmu", "coil.fmu", "detector.fmu", "load.fmu"]
    mtimes = {p: p.stat().st_mtime_ns for p in folder.glob("*.fmu")}
    code, out, err = cli(*args)  # found, not rebuilt
    assert code == 0, err
    assert {p: p.stat().st_mtime_ns for p in folder.glob("*.fmu")} == mtimes
    assert not (work / "build").exists()


def test_user_cache_falls_back_to_home_cache(monkeypatch, tmp_path):
    from fmus.build import user_cache_dir

    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))
    assert user_cache_dir() == tmp_path / ".cache" / "selfsense" / "fmus"
