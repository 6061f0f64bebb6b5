"""The saturated regime: cells over the B-H table, validated on a held-out 95 V activation."""

import math

import numpy as np
import pytest

import cosim.validate_saturation as sat
from cosim.calibration import load_cell_flux, load_eddy
from cosim.cli import main
from cosim.lumped.fit import fit_cells, lowpass
from cosim.results import read_results


def test_fit_over_a_nonlinear_static_law_recovers_a_known_cell():
    # oracle: data made by the model itself. Static current cubic in psi (a saturating
    # law), one cell R_e = 4e4 A/Wb, tau = 3 ms; psi(t) a smooth rise. The fit with
    # i_static must return that cell (1e-6: only the optimizer's tolerance is left).
    N, R_e, tau = 870.0, 4.0e4, 3e-3
    t = np.linspace(0.0, 0.04, 201)
    psi = 1.0 + 2.0 * (1.0 - np.exp(-t / 0.01))
    i_st = 0.02 * psi + 0.004 * psi**3
    i = i_st + R_e * (psi - lowpass(t, psi, tau)) / N**2
    f = fit_cells(t, i, psi, N, 1, i_static=i_st)
    assert math.isnan(f.R_m)
    assert f.R_e[0] == pytest.approx(R_e, rel=1e-6) and f.tau[0] == pytest.approx(tau, rel=1e-6)
    assert f.max_err < 1e-9 * f.i_range


def test_the_shipped_saturated_cells_are_the_fit_of_the_training_run():
    # the same FEM inputs give the same parameters to 1e-6
    f = sat.fit_saturated(3, load_cell_flux(sat.CELLS_BH))
    shipped = load_eddy(sat.CELLS_BH)
    np.testing.assert_allclose(f.R_e, shipped.R_e, rtol=1e-6)
    np.testing.assert_allclose(f.G_e, shipped.G_e, rtol=1e-6)


def test_saturated_cells_meet_the_bounds_on_the_held_out_activation():
    # held out: the 95 V activation from 50 mA (the training run starts from 21.6 mA).
    # Measured: i NRMSE 3.8 %, time to F_ex (3865 N) 1.8 % with the saturated cells (on
    # the armature's flux); the 12 V cells (coil flux) and the linear-regime cells
    # (fem_solid.toml) on the same B-H table 7.3 / 7.1 % and 4.0 / 3.3 %; the linear table
    # and the analytic law (12 V cells) 28 % / 140 % (their stand-by flux is 57 % off: the
    # B-H materials' initial permeability). Bounds: the required 5 %; the others must fail.
    rows = {(r.run, r.coil): r for r in sat.validate_saturation()}
    cal = rows[sat.HELD_OUT, "table_bh+cells_bh"]
    assert cal.calibrated and cal.passed(), cal.metrics
    assert cal.metrics["i_nrmse"] < 0.056  # 1.5 x measured, and the required 5 % above
    others = ("table_bh+cells_12V", "table_bh+cells_lin", "table_linear+cells_12V", "analytic+cells_12V")
    for coil in others:
        r = rows[sat.HELD_OUT, coil]
        assert not r.calibrated and not r.passed(), (coil, r.metrics)
        assert r.metrics["i_nrmse"] > 1.5 * cal.metrics["i_nrmse"]
    # the training run: the fit's own current within 0.5 % of the range (criterion of the
    # cell count); the force timing there is 10 % off (docs/validation.md), not a bound
    train = rows[sat.TRAIN, "table_bh+cells_bh"]
    assert train.metrics["i_max_over_range"] < 0.01 and not train.calibrated


def test_the_armature_flux_cells_time_the_force_better_than_the_coil_flux_cells(tmp_path, monkeypatch):
    # the shipped set (3 cells on the armature's flux) against the same fit on the coil's
    # flux (the set shipped before). Measured, time to F_ex: held-out activation 1.8 %
    # against 3.2 %, recovery replay 0.63 / 2.8 %, coupled 0.53 / 2.7 %; the current
    # alike (3.76 / 3.73 %, 8.57 / 8.57 %, 2.0 / 2.3 %). So the force timing must be better
    # by a margin (x 1.5) on every held-out row, the current within 10 % of the other's.
    coil = sat.write_saturated(3, tmp_path / "coil.toml", cell_flux="coil")
    monkeypatch.setitem(sat.COILS, "coil_refit", (sat.TABLE_BH, coil))
    monkeypatch.setitem(sat.RECOVERY_COILS["solid"], "coil_refit", (sat.TABLE_BH, coil))
    pair = ("table_bh+cells_bh", "coil_refit")
    rows = sat.validate_saturation([sat.HELD_OUT], pair) + sat.validate_recovery(["solid"], coils=pair)
    by = {(r.run, r.mode, r.coil): r.metrics for r in rows}
    for run, mode in ((sat.HELD_OUT, "replay"), (sat.RECOVERY, "replay"), (sat.RECOVERY, "coupled")):
        arm, old = by[run, mode, "table_bh+cells_bh"], by[run, mode, "coil_refit"]
        assert 1.5 * arm["t_force_rel"] < old["t_force_rel"], (run, mode, arm, old)
        assert arm["i_nrmse"] < 1.1 * old["i_nrmse"], (run, mode)


def test_cli_writes_the_saturation_table(tmp_path):
    # exit 1: the solid recovery's replay misses the current bound (the cells after the
    # armature's return to contact, docs/validation.md); the rest of the table passes
    args = ["validate", "laminated", "--profiles", "step_60N", "--coils", "table", "--no-plot"]
    assert main([*args, "--saturation", "--out", str(tmp_path)]) == 1
    md = (tmp_path / "saturation.md").read_text()
    assert f"| {sat.HELD_OUT} | solid | replay | table_bh+cells_bh | yes | yes |" in md
    for mode in ("replay", "coupled"):
        assert f"| {sat.RECOVERY} | laminated | {mode} | table_bh | yes | yes |" in md
    assert f"| {sat.RECOVERY} | solid | coupled | table_bh+cells_bh | yes | yes |" in md
    assert f"| {sat.RECOVERY} | solid | replay | table_bh+cells_bh | yes | no |" in md
    csv = (tmp_path / "saturation.csv").read_text().splitlines()
    assert csv[0].startswith("run,armature,mode,coil,calibrated,passed,i_nrmse,")
    assert len(csv) == 1 + 2 * len(sat.COILS) + 2 * sum(len(c) for c in sat.RECOVERY_COILS.values())
    assert main([*args, "--saturation", "--refit", "99", "--out", str(tmp_path)]) == 2


@pytest.mark.slow
def test_stored_bh_activations_regenerate():
    # the two B-H activations (Newton per step, about 50 s each on the loaded machine)
    # rerun and compared with data/fem/validation to 1e-6 of each column's range
    for run in sat.RUNS:
        new, old = sat.fem_activation(run), read_results(sat.stored(run))
        for k in ("i", "psi", "f_m"):
            assert np.abs(new[k] - old[k]).max() <= 1e-6 * np.ptp(old[k]), (run, k)


@pytest.mark.parametrize("armature", ["laminated", "solid"])
def test_stored_bh_recoveries_regenerate(armature):
    # the moving B-H FEM of recovery_bh.toml (5-8 s a run on the loaded machine) rerun and
    # compared with the stored curve to 1e-6 of each column's range (the CSV keeps 10
    # significant digits; the run is deterministic)
    new, old = sat.fem_recovery(armature), read_results(sat.recovery_stored(armature))
    np.testing.assert_allclose(new["time"], old["time"], atol=1e-12)
    for k in sat.RECOVERY_COLUMNS:
        assert np.abs(new[k] - old[k]).max() <= 1e-6 * np.ptp(old[k]), (armature, k)


def test_the_bh_table_alone_carries_the_laminated_bh_recovery():
    # laminated: no eddy currents, so the B-H table law alone is the calibrated coil.
    # Measured (replay / coupled): i NRMSE 0.17 / 0.42 %, time to F_ex 0.19 / 0.30 %,
    # x / x_max 0.40 % coupled. Bounds: the required 5 %; 1 % on the current and the
    # timing (2.4 x the measured coupled NRMSE) says the B-H statics, not luck, carry it;
    # the linear table (its stand-by flux 13 % off) must miss both bounds.
    rows = {(r.coil, r.mode): r for r in sat.validate_recovery(["laminated"])}
    for mode in ("replay", "coupled"):
        r = rows["table_bh", mode]
        assert r.calibrated and r.passed(), (mode, r.metrics)
        assert r.metrics["i_nrmse"] < 0.01 and r.metrics["t_force_rel"] < 0.01, (mode, r.metrics)
        lin = rows["table_linear", mode]
        assert not lin.calibrated and lin.metrics["i_nrmse"] > 0.5 and lin.metrics["t_force_rel"] > 0.2
    cpl = rows["table_bh", "coupled"].metrics
    assert cpl["held_same"] and cpl["x_over_xmax"] < 0.01
    assert math.isnan(rows["table_bh", "replay"].metrics["x_over_xmax"])


def test_saturated_cells_on_the_moving_bh_recovery():
    # solid: the shipped saturated cells on the moving B-H recovery. Measured: coupled (up
    # to the return to the 100 um start, 2.4 ms after the activation) i NRMSE 2.0 %,
    # time to F_ex 0.53 %, x / x_max 0.38 %: both bounds met; replay (to 30 ms) the time
    # to F_ex 0.63 % but the current 8.6 % of its range: after the armature's return to
    # contact (17 ms) the cells carry 10 % too much (a known miss, docs/validation.md;
    # the 12 V cells 22 %, no cells 52 %). 5 %: the required bound.
    rows = {(r.coil, r.mode): r for r in sat.validate_recovery(["solid"])}
    cal = rows["table_bh+cells_bh", "coupled"]
    assert cal.calibrated and cal.passed(), cal.metrics
    assert cal.metrics["held_same"] and cal.metrics["x_over_xmax"] < 0.01
    rep = rows["table_bh+cells_bh", "replay"]
    assert rep.calibrated and rep.metrics["t_force_rel"] < 0.05
    assert 0.05 < rep.metrics["i_nrmse"] < 0.1, rep.metrics  # the miss, as documented
    for coil in ("table_bh+cells_12V", "table_bh+cells_lin", "table_bh"):
        assert rows[coil, "replay"].metrics["i_nrmse"] > 2 * rep.metrics["i_nrmse"], coil
