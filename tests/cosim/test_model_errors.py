"""An FMU that cannot go on is named with its own reason; a scenario's relative files
work from any folder."""

import os
import shutil

from cosim.thesis_data import DATA

UL = DATA / "scenarios" / "ul1034_35in.toml"


def test_fmu_failure_names_the_fmu_and_its_reason(cli, fmu_dir, tmp_path):
    code, out, err = cli(
        "run",
        UL,
        "--out",
        tmp_path / "r",
        "--fmus",
        fmu_dir,
        "--no-plot",
        "--set",
        "load.kind=step",
        "--set",
        "load.F=1e9",
    )
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 1 and len(lines) == 1, err
    assert "the coil FMU" in lines[0] and "stopped at t = " in lines[0] and "internal error" not in lines[0]
    assert "solver" in lines[0]  # the FMU's own reason, not only "doStep failed"
    assert not (tmp_path / "r").exists()


def test_relative_table_file_from_the_scenario_folder(cli, fmu_dir, tmp_path, monkeypatch):
    """A copy of lab_weights.toml with a table load beside its CSV, run from its own
    folder: both engines read the table (the FMU gets the file's absolute path)."""
    sc = tmp_path / "lab_weights.toml"
    shutil.copy(DATA / "scenarios" / "lab_weights.toml", sc)
    (tmp_path / "ramp.csv").write_text("time,F_ex\n0,0\n0.01,0\n0.03,40\n0.1,40\n")
    monkeypatch.chdir(tmp_path)
    over = [
        "--set",
        "load.kind=table",
        "--set",
        "load.file=ramp.csv",
        "--set",
        "run.stop_time=0.05",
        "--no-plot",
    ]
    assert cli("run", "lab_weights.toml", "--out", "co", "--fmus", fmu_dir, *over)[0] == 0
    assert cli("reference", "lab_weights.toml", "--out", "ref", *over)[0] == 0
    assert os.path.isfile("co/results.csv") and os.path.isfile("ref/results.csv")


def test_foreign_fmu_is_named_not_offered_for_overwriting(cli, fmu_dir, tmp_path):
    """A folder where coil.fmu is another model (here the load FMU under the coil's name):
    one line naming what the file is, no suggestion to rebuild over it."""
    fmus = tmp_path / "fmus"
    fmus.mkdir()
    for n in ("circuit", "detector", "load"):
        shutil.copy(fmu_dir / f"{n}.fmu", fmus / f"{n}.fmu")
    shutil.copy(fmu_dir / "load.fmu", fmus / "coil.fmu")
    code, _, err = cli("run", UL, "--out", tmp_path / "r", "--fmus", fmus, "--no-plot")
    assert code == 2 and "is the model 'load', not selfsense's 'coil'" in err and "--force" not in err
