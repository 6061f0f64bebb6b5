"""``selfsense fem run|static``: outputs, and bad input refused before anything is solved."""

import json
import re
from pathlib import Path

import numpy as np
import pytest

from cosim.results import read_results

REPO = Path(__file__).resolve().parents[2]
CASE = REPO / "data" / "fem" / "cases" / "default.toml"
FAST = ["--set", "mesh.h_core=2e-3", "--set", "mesh.h_air=1.6e-2", "--set", "mesh.h_skin=1.5e-4"]


def test_run_writes_results_fields_and_figures(cli, tmp_path):
    out = tmp_path / "run"
    code, text, err = cli(
        "fem",
        "run",
        CASE,
        "--out",
        out,
        *FAST,
        "--set",
        "run.stop_time=0.02",
        "--set",
        "run.output_interval=1e-3",
        "--set",
        "solver.step=5e-4",
        "--set",
        "solver.snapshot_interval=5e-3",
    )
    assert code == 0, err
    # the size and an estimate before the run starts (cosim.fem_estimate); 0.02 s of 0.5 ms
    m = re.search(r"fem run: (\d+) unknowns, (\d+) steps \(fixed armature\); about ([\d.e+-]+) s", err)
    assert m and int(m.group(2)) == 40 and float(m.group(3)) > 0, err
    res = read_results(out / "results.csv")
    for k in ("time", "i", "V_sens", "psi", "phi", "x", "v", "f_m", "P_eddy", "W_mag"):
        assert k in res
    assert res["time"][-1] == pytest.approx(0.02)
    assert np.all(np.diff(res["i"]) > 0)  # switch-on: the current rises
    s = json.loads((out / "summary.json").read_text())
    # error-controlled steps (the default solver.tolerance): one factorisation per step
    # size h_max / 2^k, k = 0..LEVELS, plus the two of the Richardson-Euler first step
    from fem.adaptive import LEVELS

    assert s["energy_balance_ok"] and 3 <= s["factorizations"] <= LEVELS + 3
    import meshio
    from meshio.xdmf import TimeSeriesReader

    r = TimeSeriesReader(str(out / "fields.xdmf"))
    r.read_points_cells()
    assert r.num_steps == 5
    _, pd, cd = r.read_data(r.num_steps - 1)
    assert {"A_z"} <= set(pd) and {"B", "J_eddy", "region"} <= set(cd)
    assert meshio.read(out / "mesh.vtu").cell_data["region"][0].max() == 4
    assert (out / "fields.h5").stat().st_size > (out / "fields.xdmf").stat().st_size  # binary
    assert (out / "flux_lines.png").stat().st_size > 1000


def test_static_tables(cli, tmp_path):
    out = tmp_path / "static"
    code, text, err = cli(
        "fem",
        "static",
        CASE,
        "--out",
        out,
        *FAST,
        "--set",
        "static.openings=[0.0, 1e-4]",
        "--set",
        "static.currents=[0.0216]",
    )
    assert code == 0, err
    # the job's size and an estimate from one timed solve, before it starts
    # (2 openings x 1 current x 3 solves each: the solve and the virtual-work pair)
    assert re.search(r"fem static: 2 openings x 1 currents, 6 solves of \d+ unknowns; about \d+ s", err), err
    data = np.loadtxt(out / "static.csv", delimiter=",", skiprows=1, ndmin=2)
    assert data.shape == (2, 10)
    # eggshell and virtual work agree (1 %), the force falls with the opening
    assert np.allclose(data[:, 5], data[:, 6], rtol=0.01)
    assert data[1, 5] < data[0, 5]
    assert "stand-by" in text


@pytest.mark.parametrize(
    "setting, words",
    [
        ("geometry.w_outer=0.0", "geometry.w_outer"),
        ("geometry.coil_clearance=-0.002", "overlap"),
        ("coil.x0=0.0", "coil.x0"),
        ("mesh.h_skin=6e-4", "too coarse for the armature skin depth"),
        ("coil.A_eq=0.002", "coil.A_eq"),
        ("materials.armature=woven", "materials.armature"),
        ("solver.step=3e-3", "solver.step"),
    ],
)
def test_bad_input_refused_before_solving(cli, tmp_path, setting, words):
    out = tmp_path / "bad"
    code, text, err = cli("fem", "run", CASE, "--out", out, "--set", setting)
    assert code == 2 and words in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()  # nothing written


def test_laminated_coarse_mesh_is_fine(cli, tmp_path):
    # no eddy currents in a laminated armature: the skin-depth check does not apply
    code, _, err = cli(
        "fem",
        "run",
        CASE,
        "--out",
        tmp_path,
        "--set",
        "mesh.h_skin=6e-4",
        "--set",
        "materials.armature=laminated",
        "--set",
        "run.stop_time=0.005",
        "--set",
        "solver.step=5e-4",
    )
    assert code == 0, err


def test_run_eddy_extraction_columns(cli, tmp_path):
    # solid vs laminated: the eddy-displacement (5.43) is large while the flux builds up
    # in the solid armature and only the small leakage/length offset when laminated
    x_e = {}
    for arm in ("laminated", "solid"):
        code, _, err = cli(
            "fem",
            "run",
            CASE,
            "--out",
            tmp_path / arm,
            *FAST,
            "--set",
            f"materials.armature={arm}",
            "--set",
            "run.stop_time=0.02",
            "--set",
            "solver.step=5e-4",
            "--set",
            "run.output_interval=5e-4",
        )
        assert code == 0, err
        r = read_results(tmp_path / arm / "results.csv")
        assert {"phi_fl", "i_eddy_aux", "x_eddy", "x_eddy_aux"} <= set(r)
        x_e[arm] = r["x_eddy"][1:]
    assert np.all(abs(x_e["laminated"]) < 0.05 * 6.11e-5)  # FEM l_eff within 5 % of l
    assert x_e["solid"][0] > 2 * 6.11e-5  # eddy currents: x_eddy > l
    assert np.all(np.diff(x_e["solid"]) < 0)  # decays as the eddies die


def test_run_with_motion_pulls_the_armature_off(cli, tmp_path):
    code, _, err = cli(
        "fem",
        "run",
        CASE,
        "--out",
        tmp_path,
        *FAST,
        "--set",
        "solver.motion=true",
        "--set",
        "load.F=100",
        "--set",
        "load.t_start=0.002",
        "--set",
        "run.initial=standby",
        "--set",
        "run.stop_time=0.02",
        "--set",
        "solver.step=2e-4",
        "--set",
        "run.output_interval=2e-4",
    )
    assert code == 0, err
    r = read_results(tmp_path / "results.csv")
    assert r["x"][r["time"] < 0.002].max() == 0.0 and r["x"][-1] > 1e-3
    assert {"F_ex", "P_mech"} <= set(r)
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["motion"] and s["energy_balance_ok"]


def test_motion_refuses_an_unknown_material_model(cli, tmp_path):
    # B-H with motion runs (tests/fem/test_fem_moving_bh.py); an unknown model is refused
    code, _, err = cli(
        "fem",
        "run",
        CASE,
        "--out",
        tmp_path / "x",
        "--set",
        "solver.motion=true",
        "--set",
        "materials.core_model=hysteretic",
    )
    assert code == 2 and "materials.core_model" in err and "'bh'" in err


def test_high_voltage_activation_recovers_the_armature(cli, tmp_path):
    case = REPO / "data" / "fem" / "cases" / "separation.toml"
    code, _, err = cli(
        "fem",
        "run",
        case,
        "--out",
        tmp_path,
        *FAST,
        "--set",
        "circuit.activation=direct",
        "--set",
        "solver.t_activate=0.012",
        "--set",
        "run.stop_time=0.03",
    )
    assert code == 0, err
    r = read_results(tmp_path / "results.csv")
    before = r["time"] <= 0.012
    assert r["x"][before][-1] > 1.5e-4  # separating under 16 N
    assert r["x"][-1] == 0.0 and r["i"][-1] > 0.1  # 95 V: pulled back, held
    assert np.all(r["V_sens"][~before] == 95.0)  # R_on = 0: terminals at V_up
    s = json.loads((tmp_path / "summary.json").read_text())
    # one sparse LU each: Euler start + BDF2 in stand-by, Euler at the switch (BDF2
    # across the drive's jump is first order) + BDF2 after it
    assert s["energy_balance_ok"] and s["factorizations"] == 4


@pytest.mark.parametrize(
    "over, key",
    [
        ("geometry.armature_thickness=1e-9", "geometry.armature_thickness"),  # f_m = -0.00 N before
        ("geometry.w_window=1", "geometry.w_window"),  # 97k DOFs, 132 s before
        ("mesh.max_nodes=1000", "mesh.max_nodes"),  # the default mesh: 5,301
        # 2e9 recorded steps: killed by the kernel's OOM killer at 24 GB before
        ("run.stop_time=1e6", "run.max_steps"),
    ],
)
def test_absurd_geometry_and_meshes_are_refused(cli, tmp_path, over, key):
    code, _, err = cli("fem", "run", CASE, "--set", over, "--out", tmp_path / "o")
    assert code == 2 and key in err and len([ln for ln in err.splitlines() if ln.strip()]) == 1


def test_a_long_run_passes_with_max_steps_raised():
    from cosim.fem_case import load_case

    case = load_case(CASE, ["run.stop_time=200", "run.max_steps=1000000"])  # 400,000 steps of 0.5 ms
    assert case["run"]["stop_time"] / case["solver"]["step"] == pytest.approx(4e5)
