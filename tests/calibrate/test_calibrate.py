"""Calibration of lumped eddy cells: recovery of known cells, and the FEM solid-armature
transient reproduced by the reference model with the fitted cells."""

from pathlib import Path

import numpy as np
import pytest

from cosim.lumped.constants import MU0
from cosim.lumped.fit import fit_cells, fit_cells_runs, lowpass
from cosim.reference import simulate
from cosim.results import read_results
from cosim.thesis_data import DATA, scenario

#: the default FEM case on a coarse mesh, a 20 ms switch-on: the calibrate tests' input
COARSE_CASE = str(DATA / "fem" / "cases" / "default.toml")
COARSE_OVERRIDES = (
    "mesh.h_core=2e-3",
    "mesh.h_air=1.6e-2",
    "mesh.h_skin=1.5e-4",
    "run.stop_time=0.02",
    "solver.step=5e-4",
    "run.output_interval=5e-4",
)


def test_lowpass_is_exact_for_a_ramp():
    # tau z' = y - z with y = t, z(0) = 0: z = t - tau (1 - exp(-t/tau)); uniform and not
    for t in (np.linspace(0, 1, 101), np.sort(np.r_[np.linspace(0, 1, 60), [0.3001, 0.5002]])):
        z = lowpass(t, t.copy(), 0.1)
        assert np.max(np.abs(z - (t - 0.1 * (1 - np.exp(-t / 0.1))))) < 1e-13


def test_recovers_known_cells(tmp_path):
    cal = tmp_path / "true.toml"
    cal.write_text("[eddy]\nR_e = [3e5, 1.5e6]\nG_e = [600.0, 300.0]\n")
    sc = scenario(
        "t",
        run={"stop_time": 0.05, "output_interval": 2e-5, "initial": "zero"},
        coil={
            "N": 870.0,
            "A_eq": 0.0016,
            "l": 6.11e-5,
            "x0": 1.26e-5,
            "R_c": 54.5,
            "eddy": "calibration",
            "calibration": str(cal),
        },
        circuit={"V_sup": 12.2, "Z_x": 189.5, "activation": "none"},
    )
    r = simulate(sc)
    f = fit_cells(r.time, r.columns["i"], r.columns["psi"], 870.0, 2)
    # 10 samples per fastest time constant: the piecewise-linear flux between samples
    # costs about 1e-4 in the parameters; 1e-3 is the bound, far below the cells' spread
    assert f.tau == pytest.approx([2e-4, 2e-3], rel=1e-3)
    assert f.R_e == pytest.approx([1.5e6, 3e5], rel=1e-3)
    assert f.R_m == pytest.approx((6.11e-5 + 1.26e-5) / (MU0 * 0.0016), rel=1e-6)


def _two_cell_runs(swing: float):
    """A held and a "moving" run made by a two-cell law: ``(N, R_e, tau, runs)``. The
    moving run's flux is ``0.1 + swing sin(2 pi 30 t)`` Wb (a larger swing reaches lower
    flux, where the x_eddy factor ~ 1/psi is large)."""
    N, R_m, R_e, tau = 870.0, 3.6e4, np.array([2e5, 2e4]), np.array([1e-3, 2e-2])
    t = np.linspace(0.0, 0.1, 2001)
    runs = []
    for psi, st in (
        (0.1 * (1 - np.exp(-t / 0.01)), lambda p: R_m * p / N**2),
        (0.1 + swing * np.sin(2 * np.pi * 30 * t), lambda p: R_m * (1 + 40 * t) * p / N**2),
    ):
        i = st(psi) + sum(r * (psi - lowpass(t, psi, k)) for r, k in zip(R_e, tau)) / N**2
        runs.append((t, i, psi, st(psi)))
    return N, R_e, tau, runs


def test_joint_fit_recovers_known_cells_from_a_held_and_a_moving_run():
    # oracle: two runs made by the cell law itself, i = i_static + sum R_e (psi - psi_k) / N^2
    # with psi_k the exact low-pass of the piecewise-linear psi (cosim.lumped.fit.lowpass):
    # a held run (i_static = R_m psi / N^2) and a "moving" one with another static law
    # (i_static of a gap opening in time). The joint fit must return the cells (1e-6), a
    # residual at rounding, and each run's errors.
    N, R_e, tau, runs = _two_cell_runs(0.03)
    t = runs[0][0]
    f = fit_cells_runs(runs, N, 2)
    np.testing.assert_allclose(f.R_e, R_e, rtol=1e-6)
    np.testing.assert_allclose(f.tau, tau, rtol=1e-6)
    assert len(f.per_run) == len(f.per_run_rms) == 2 and max(f.per_run) < 1e-8 and f.cost < 1e-12
    # one run alone is fit_cells with i_static, to rounding
    g = fit_cells(t, runs[1][1], runs[1][2], N, 2, i_static=runs[1][3])
    np.testing.assert_allclose(g.R_e, R_e, rtol=1e-6)
    with pytest.raises(ValueError, match="fixed R_m"):
        fit_cells_runs([(t, runs[0][1], runs[0][2], None), runs[1]], N, 2)


def test_fem_solid_armature_reproduced_by_the_calibrated_reference(cli, tmp_path):
    lam, sol = DATA / "fem" / "switch_on_laminated.csv", DATA / "fem" / "switch_on_solid.csv"
    out = tmp_path / "solid.toml"
    code, text, err = cli("calibrate", sol, "--static", lam, "--cells", "4", "--out", out)
    assert code == 0, err
    d = read_results(sol)
    gap = float(out.read_text().split("gap_length = ")[1].split()[0])
    # the same switch-on (12 V through 500 ohm from zero) on the lumped reference with the cells
    sc = scenario(
        "t",
        run={"stop_time": float(d["time"][-1]), "output_interval": float(d["time"][1]), "initial": "zero"},
        coil={
            "N": 870.0,
            "A_eq": 0.0016,
            "l": gap - 1.26e-5,
            "x0": 1.26e-5,
            "R_c": 54.5,
            "eddy": "calibration",
            "calibration": str(out),
        },
        circuit={"V_sup": 12.0, "Z_x": 500.0, "activation": "none"},
    )
    r = simulate(sc)
    err = np.max(np.abs(r.columns["i"] - d["i"])) / np.ptp(d["i"])
    assert err < 5e-3  # 4 cells fit the FEM current to 0.11 %; the ODE adds nothing visible
    # without the cells (the laminated lumped coil) the same current is far off
    sc["coil"]["eddy"] = "none"
    assert np.max(np.abs(simulate(sc).columns["i"] - d["i"])) / np.ptp(d["i"]) > 0.1


def test_laminated_needs_no_cell():
    d = read_results(DATA / "fem" / "switch_on_laminated.csv")
    f = fit_cells(d["time"], d["i"], d["psi"], 870.0, 0)
    assert f.max_err < 1e-6 * f.i_range


def test_x_eddy_weight_keeps_exact_cells_and_moves_a_short_fit_to_low_flux():
    # with data the cell law makes, any weight of the x_eddy rows returns the cells (their
    # residual is zero at the true cells); with one cell for two the weighted fit trades
    # current error at high flux for error at low flux, where the x_eddy factor
    # (~ 1 / psi) is large: its largest x_eddy error must fall and its squared current
    # error (the unweighted objective, least for the unweighted fit) rise
    N, R_e, tau, runs = _two_cell_runs(0.09)
    psi = runs[1][2]
    factor = [None, 1.0 / np.abs(psi)]
    for w in (0.0, 1.0, 100.0):
        f = fit_cells_runs(runs, N, 2, x_eddy=factor, x_eddy_weight=w)
        np.testing.assert_allclose(f.R_e, R_e, rtol=1e-6)
        np.testing.assert_allclose(f.tau, tau, rtol=1e-6)
        assert np.isnan(f.per_run_x_eddy[0]) and f.per_run_x_eddy[1] < 1e-6
    a = fit_cells_runs(runs, N, 1, x_eddy=factor)
    b = fit_cells_runs(runs, N, 1, x_eddy=factor, x_eddy_weight=1e4)
    assert b.per_run_x_eddy[1] < 0.5 * a.per_run_x_eddy[1]
    current_cost = lambda f: sum(r[0].size * e**2 for r, e in zip(runs, f.per_run_rms))  # noqa: E731
    assert current_cost(a) == pytest.approx(a.cost, rel=1e-9)
    assert current_cost(b) > current_cost(a) and b.cost > current_cost(b)
    with pytest.raises(ValueError, match="entries for 2 runs"):
        fit_cells_runs(runs, N, 1, x_eddy=factor[:1], x_eddy_weight=1.0)
    with pytest.raises(ValueError, match="one per sample"):
        fit_cells_runs(runs, N, 1, x_eddy=[None, psi[:5]], x_eddy_weight=1.0)


def test_cli_refuses_an_x_eddy_weight_it_cannot_use(cli, tmp_path):
    out = tmp_path / "c.toml"
    code, _, err = cli("calibrate", COARSE_CASE, "--x-eddy-weight", "1", "--out", out)
    assert code == 2 and "--x-eddy-weight needs --motion" in err and len(err.strip().splitlines()) == 1
    code, _, err = cli("calibrate", COARSE_CASE, "--x-eddy-weight", "-1", "--motion", "m.toml", "--out", out)
    assert code == 2 and "expected a finite number >= 0" in err
    code, _, err = cli(
        "calibrate", DATA / "fem" / "switch_on_solid.csv", "--x-eddy-weight", "1", "--out", out
    )
    assert code == 2 and "--x-eddy-weight 1" in err and "FEM case TOML" in err
    assert not out.exists()


def test_cli_refuses_a_moving_armature_and_bad_files(cli, tmp_path):
    code, _, err = cli("calibrate", DATA / "fem" / "separation_solid.csv", "--out", tmp_path / "c.toml")
    assert code == 2 and "armature moves" in err
    bad = tmp_path / "bad.csv"
    bad.write_text("time,i\n0,0\n1,1\n")
    code, _, err = cli("calibrate", bad, "--out", tmp_path / "c.toml")
    assert code == 2 and "'psi'" in err
    # a moving training run needs a FEM case to calibrate from
    code, _, err = cli(
        "calibrate", DATA / "fem" / "switch_on_solid.csv", "--motion", "m.toml", "--out", tmp_path / "c.toml"
    )
    assert code == 2 and "--motion m.toml" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "c.toml").exists()
    # so does the armature-flux structure (it needs the table's psi_a column)
    code, _, err = cli(
        "calibrate",
        DATA / "fem" / "switch_on_solid.csv",
        "--cell-flux",
        "armature",
        "--out",
        tmp_path / "c.toml",
    )
    assert code == 2 and "--cell-flux armature" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "c.toml").exists()


def test_calibrate_from_a_fem_case_is_reproducible_and_states_its_cell_count(tmp_path):
    # `selfsense calibrate FEM_CASE.toml` (coarse mesh, 20 ms switch-on, small table grid):
    # the same FEM inputs give the same parameters to 1e-6 (the required bound; the runs
    # are deterministic, so they agree to rounding), the cell count follows the stated
    # criterion, and the file carries its provenance and loads as a calibration
    import tomllib

    from cosim.calibrate_case import calibrate_case
    from cosim.calibration import load_eddy

    case, over = COARSE_CASE, list(COARSE_OVERRIDES)
    runs = [
        calibrate_case(
            case,
            str(tmp_path / f"c{k}.toml"),
            over,
            max_cells=3,
            openings=[0.0, 1e-4, 1e-3],
            currents=[0.0, 0.05, 0.2],
        )
        for k in (1, 2)
    ]
    a, b = runs
    assert a.n_cells == b.n_cells and a.fit.R_e.size == a.n_cells
    assert np.allclose(a.fit.R_e, b.fit.R_e, rtol=1e-6) and np.allclose(a.fit.G_e, b.fit.G_e, rtol=1e-6)
    ok = [n for n, r in sorted(a.residuals.items()) if r <= 0.005]
    assert a.n_cells == (ok[0] if ok else min(a.residuals, key=a.residuals.get))
    assert a.residuals[0] > a.residuals[a.n_cells]  # the cells earn their place
    doc = tomllib.loads(a.path.read_text())
    assert doc["provenance"]["cells"] == a.n_cells and doc["provenance"]["armature"] == "solid"
    assert (tmp_path / doc["table"]["path"]).is_file()
    assert load_eddy(a.path).R_e.size == a.n_cells


def test_calibrate_on_the_armature_flux_is_reproducible_and_says_so(tmp_path):
    # `--cell-flux armature` (coarse mesh, 20 ms switch-on, small table grid): the same FEM
    # inputs give the same cells to 1e-6 (the required bound), the file says which flux
    # the cells follow, and the cells differ from the coil-flux fit of the same run (the
    # drive psi_a(t) and current i_a differ from psi(t), i_s by the leakage)
    import tomllib

    from cosim.calibrate_case import calibrate_case

    case, over = COARSE_CASE, list(COARSE_OVERRIDES)
    kw = dict(max_cells=2, openings=[0.0, 1e-4, 1e-3], currents=[0.0, 0.05, 0.2])
    a, b = (
        calibrate_case(case, str(tmp_path / f"a{k}.toml"), over, cell_flux="armature", **kw) for k in (1, 2)
    )
    c = calibrate_case(case, str(tmp_path / "c.toml"), over, **kw)
    assert a.n_cells == b.n_cells and a.fit.R_e.size == a.n_cells > 0
    assert np.allclose(a.fit.R_e, b.fit.R_e, rtol=1e-6) and np.allclose(a.fit.G_e, b.fit.G_e, rtol=1e-6)
    doc = tomllib.loads(a.path.read_text())
    assert doc["eddy"]["cell_flux"] == "armature" and "--cell-flux armature" in doc["source"]
    assert "cell_flux" not in tomllib.loads(c.path.read_text())["eddy"]
    assert a.n_cells != c.n_cells or not np.allclose(a.fit.R_e, c.fit.R_e, rtol=1e-3)
    with pytest.raises(ValueError, match="cell_flux"):
        calibrate_case(case, str(tmp_path / "d.toml"), over, cell_flux="leakage", **kw)


def test_armature_drive_needs_the_psi_a_column(tmp_path):
    # a table without psi_a cannot split the flux: a clear error naming the file and column
    from cosim.calibrate_case import armature_drive

    head = "x,i,psi,W_co,f_m,newton_iterations\n"
    rows = "".join(f"{x},{i},{(2 - x * 1e3) * i},0,0,0\n" for x in (0.0, 1e-3) for i in (0.0, 1.0))
    (tmp_path / "old.csv").write_text(head + rows)
    with pytest.raises(ValueError, match=r"old\.csv.*psi_a"):
        armature_drive(tmp_path / "old.csv", [0.1], [0.2], [0.0])


ROOT = Path(__file__).resolve().parents[2]
REGEN = ("partial", "solid")


def _shipped_overrides(armature: str) -> list:
    # a step-converged 1.25e-5 s (at 5e-5 s the first row after a 95 V switch is off by
    # 1.8 % of training_activation's x_eddy peak), written every 5e-5 s so that the fit
    # sees the first 50 us after each switch (docs/validation.md, "Step-converged training")
    return [
        f"materials.armature={armature}",
        "mesh.h_skin=1e-4",
        "solver.step=1.25e-5",
        "run.output_interval=5e-5",
    ]


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory):
    """Both shipped calibrations rerun from the expected command, one Dask worker each
    (the 2 cores at once: 45 s instead of 70 s): ``{armature: CaseCalibration}``."""
    import operator
    import tomllib
    from functools import partial

    from cosim.calibrate_case import calibrate_case
    from cosim.cluster import map_runs

    out = tmp_path_factory.mktemp("regen")
    case = str(ROOT / "data/fem/cases/default.toml")
    calls = []
    for armature in REGEN:
        doc = tomllib.loads((ROOT / f"data/calibration/fem_{armature}.toml").read_text())
        motion = [str(ROOT / m) for m in doc["provenance"]["motion_case"]]
        over, dest = _shipped_overrides(armature), str(out / f"{armature}.toml")
        kw = dict(max_cells=6, motion=motion, cell_flux="armature", x_eddy_weight=0.3)
        calls.append((partial(calibrate_case, case, dest, over, **kw),))
    return dict(zip(REGEN, map_runs(operator.call, calls, None, 2, name="selfsense-test-regen")))


@pytest.mark.slow
@pytest.mark.parametrize("armature", REGEN)
def test_shipped_calibration_and_linear_table_regenerate(regenerated, armature):
    # the shipped data/calibration/fem_<armature>.toml and data/fem/tables_linear.csv are
    # what the file's `source` command writes (`selfsense calibrate
    # data/fem/cases/default.toml --motion training_motion.toml --motion
    # training_activation.toml --set materials.armature=<armature> --set mesh.h_skin=1e-4
    # --set solver.step=1.25e-5 --set run.output_interval=5e-5 --cells 6 --cell-flux
    # armature --x-eddy-weight 0.3`, solid with the three held 95 V runs
    # training_held_95V_*um.toml as further --motion cases; the case's mesh before its
    # finer skin grading; 25-45 s each on the loaded machine, the two at once): the same
    # FEM inputs give the same parameters to 1e-6 (the required band; the runs are
    # deterministic) and the same table to 1e-6 of each column's range
    import tomllib

    doc = tomllib.loads((ROOT / f"data/calibration/fem_{armature}.toml").read_text())
    assert (
        doc["provenance"]["overrides"] == _shipped_overrides(armature)
        and doc["eddy"]["cell_flux"] == "armature"
    )
    weight = float(doc["provenance"]["x_eddy_weight"])
    assert weight == 0.3 and doc["source"].endswith(f" --x-eddy-weight {weight:g}")
    assert (len(doc["provenance"]["motion_case"]) == 5) == (armature == "solid"), doc["provenance"]
    new = regenerated[armature]
    assert new.n_cells == len(doc["eddy"]["R_e"]) == doc["provenance"]["cells"]
    np.testing.assert_allclose(new.fit.R_e, doc["eddy"]["R_e"], rtol=1e-6)
    np.testing.assert_allclose(new.fit.G_e, doc["eddy"]["G_e"], rtol=1e-6)
    a, b = read_results(new.table), read_results(ROOT / "data/fem/tables_linear.csv")
    for k in ("x", "i", "psi", "psi_a", "W_co", "f_m"):
        assert np.abs(a[k] - b[k]).max() <= 1e-6 * np.ptp(b[k]), k
