"""The held-out FEM profiles of `selfsense validate` beyond the 16 N separation.

Measured numbers (docs/validation.md, `selfsense validate`) are quoted beside each bound;
bounds are the measured value x 1.5 (room for BLAS/solver differences between machines,
still tight enough to catch a regression of the law or the cells) unless a physical or
the required bound is stricter.
"""

import math

import numpy as np
import pytest

import cosim.validate as val
from cosim.lumped.coil import CoilParams
from cosim.lumped.constants import MU0
from cosim.lumped.eddy_cells import NO_EDDY
from cosim.lumped.replay import replay
from cosim.results import read_results
from cosim.validate_profiles import PROFILES, STORED_COLUMNS, fem_curves, regenerate, stored_path

NEW = [n for n in PROFILES if n != "separation"]
#: the recoveries by the capacitor and the supplementary inductor (laminated and solid)
CIRCUITS = [n for n in PROFILES if n.startswith(("recovery_cap", "recovery_ind"))]


def test_replay_with_a_switched_drive_is_the_rl_exponential():
    # oracle: the analytic coil at a fixed opening is a linear RL circuit; switched at
    # t_b from (12 V, 500 ohm) to (95 V, 0 ohm) its current is
    # i_inf + (i_sb - i_inf) exp(-(t - t_b) R / L) with L = mu0 N^2 A_eq / (l + x0 + x)
    c = CoilParams(870, 1.6e-3, 6.11e-5, 1.26e-5, 54.5, 1.58, NO_EDDY)
    t = np.linspace(0.0, 0.02, 201)
    x = np.full(t.size, 1e-4)
    t_b = 0.008
    res = replay(
        c,
        t,
        x,
        lambda s: 95.0 if s > t_b + 1e-12 else 12.0,
        lambda s: 0.0 if s > t_b + 1e-12 else 500.0,
        breaks=(t_b,),
    )
    L = MU0 * 870**2 * 1.6e-3 / (6.11e-5 + 1.26e-5 + 1e-4)
    i_sb, i_inf = 12.0 / 554.5, 95.0 / 54.5
    want = np.where(t <= t_b, i_sb, i_inf + (i_sb - i_inf) * np.exp(-(t - t_b) * 54.5 / L))
    # rtol 1e-9 of the integrator: 1e-7 of the current's range is far above its error
    assert np.abs(res["i"] - want).max() < 1e-7 * (want.max() - i_sb)
    assert res["V_sens"][t <= t_b] == pytest.approx(12.0 - 500.0 * i_sb)
    assert res["V_sens"][t > t_b] == pytest.approx(95.0)


def test_a_stored_fem_profile_is_what_the_fem_case_computes():
    # the fast twin of the slow regeneration: the first 10 ms of the 60 N step (laminated,
    # 200 steps of 5e-5 s on the shipped mesh, 5 ms of them moving) rerun and compared with
    # the stored curve's first rows (the same steps: a shorter run is a prefix). The run
    # is deterministic (direct solves); 1e-6 of each column's range allows for BLAS
    # rounding across machines, the CSV holds 10 digits.
    p = PROFILES["step_60N"]
    new = fem_curves(p, "laminated", ["run.stop_time=0.01"])
    old = read_results(stored_path(p, "laminated"))
    n = new["time"].size
    np.testing.assert_allclose(new["time"], old["time"][:n], atol=1e-12)
    for k in STORED_COLUMNS:
        assert np.abs(new[k] - old[k][:n]).max() <= 1e-6 * max(np.ptp(old[k]), 1e-30), k


@pytest.mark.parametrize("profile", list(PROFILES))
def test_laminated_table_coil_meets_the_bounds_in_replay(profile):
    # laminated (sigma = 0): the FEM's x(t) replayed on the table coil isolates the static
    # law. Measured over the 8 step-converged profiles without a capacitor or inductor:
    # V_rms <= 0.032 % of the dip, dip <= 0.046 %, x_eddy <= 0.05 % of its peak, i NRMSE
    # <= 0.032 %, psi NRMSE <= 0.018 % (with the FEM's old 0.2 ms step the recoveries' i
    # NRMSE was 1.1 %: the FEM's error, docs/validation.md, "Step-converged profiles").
    (row,) = val.validate_profile(profile, "laminated", ("table",), ("replay",))
    m = row.metrics
    assert row.calibrated and row.passed(), m
    assert m["V_rms_over_dip"] < 5e-4 and m["dip_rel"] < 7e-4 and m["x_eddy_over_peak"] < 8e-4
    assert m["i_nrmse"] < 5e-4 and m["psi_nrmse"] < 3e-4


@pytest.mark.parametrize(
    "profile, variant",
    # the capacitor and inductor recoveries' V_sens windows end at the activation: the same
    # window as recovery_12ms's (their post-activation i and psi: docs/validation.md)
    [(p, v) for p in PROFILES if p not in CIRCUITS for v in ("partial", "solid")],
)
def test_tables_and_cells_each_earn_their_place_in_replay(profile, variant):
    # conducting armatures, FEM x(t) imposed. Measured V_rms / dip of the calibrated coil
    # (table + cells on the armature flux, fitted to the held switch-on, the moving
    # training run and the 95 V training activation at once): solid 0.12 % (ramp) ..
    # 0.61 % (recovery at 8 ms), partial 0.05 .. 0.26 %; the analytic coil and the table
    # without cells are 0.38 .. 23 %, and the calibrated coil at most 0.12 x (solid,
    # recovery at 8 ms) and 0.18 x (partial, recovery at 8 ms) the better of the two. The
    # analytic law has no psi_a: for solid it takes the cells fitted on the coil's flux
    # (fem_solid_coilflux.toml), 4.8 .. 13.7 %, so the calibrated coil is at most 0.13 x
    # the best of the three; partial ships no such cells (no analytic+cells row).
    # Bounds: 1.5 x the largest measured error, and at most 0.3 x the best of the others.
    coils = ("analytic", "analytic+cells", "table", "table+cells")
    rows = {r.coil: r.metrics for r in val.validate_profile(profile, variant, coils, ("replay",))}
    assert ("analytic+cells" in rows) == (variant == "solid")
    calm = rows.pop("table+cells")
    cal = calm["V_rms_over_dip"]
    assert cal < {"solid": 0.0095, "partial": 0.004}[variant]
    assert cal < 0.3 * min(m["V_rms_over_dip"] for m in rows.values())
    # both alarms within one detector sample (0.1 ms) on every profile: measured <= 0.043 ms
    # (threshold), one sample (GLR)
    assert calm["t_alarm_s"] <= val.BOUNDS["t_alarm_s"]
    assert calm["t_glr_s"] <= val.BOUNDS["t_glr_s"] * (1 + 1e-9)


@pytest.mark.parametrize("profile", ["recovery_8ms", "recovery_12ms", "recovery_16ms"])
def test_partial_cells_meet_the_x_eddy_bound_on_the_95_V_recoveries(profile):
    # the partial armature's 6 cells, fitted with the training runs' x_eddy errors in the
    # objective (calibrate --x-eddy-weight 0.3) on a step-converged FEM (1.25e-5 s, written
    # every 5e-5 s): measured x_eddy / peak 3.83 / 3.72 / 1.66 % (replay) and 4.14 / 2.18 /
    # 1.00 % (coupled) on the recoveries at 8 / 12 / 16 ms, against 11-40 % with the 2
    # cells the current criterion alone picked. The bound is the required one, 5 % of the
    # FEM curve's peak, with every other bound of the row; and again on the FEM written
    # every 5e-5 s at the converged step, not only on the stored 0.2 ms rows, which skip
    # the first 0.2 ms after the switch (measured 3.95 / 3.68 / 1.68 % and 4.13 / 2.51 /
    # 0.99 %; the cells fitted at the 5e-5 s step, written every 1e-4 s, shipped before,
    # read 6.2 / 6.0 / 2.2 % and 8.3 / 5.7 / 2.0 % there, at the first row after the
    # switch: docs/validation.md, "Step-converged training")
    fine = fem_curves(PROFILES[profile], "partial", extra=("solver.step=1.25e-5", "run.output_interval=5e-5"))
    assert fine["time"].size > 3 * read_results(stored_path(PROFILES[profile], "partial"))["time"].size
    for fem in (None, fine):
        for r in val.validate_profile(profile, "partial", ("table+cells",), fem=fem):
            assert r.metrics["x_eddy_over_peak"] <= val.BOUNDS["x_eddy_over_peak"], (r.mode, r.metrics)
            assert r.passed(), (r.mode, r.metrics)


@pytest.mark.parametrize("profile", ["recovery_8ms", "recovery_12ms", "recovery_16ms"])
def test_solid_cells_meet_the_x_eddy_bound_coupled_on_the_95_V_recoveries(profile):
    # the solid armature's 6 cells fitted with three held 95 V activations (0, 200, 500 um)
    # as training runs: measured x_eddy / peak coupled 2.8 / 2.5 / 2.9 % (8 / 12 / 16 ms;
    # 7.1-9.9 % with the cells fitted without them), every other bound of the row met; the
    # replay still misses (6.0 / 8.0 / 6.4 %, at the return to contact: docs/validation.md)
    (row,) = val.validate_profile(profile, "solid", ("table+cells",), ("coupled",))
    assert row.metrics["x_eddy_over_peak"] <= val.BOUNDS["x_eddy_over_peak"], row.metrics
    assert row.passed(), row.metrics


def test_held_95_V_training_lowers_the_solid_miss_right_after_the_switch(tmp_path):
    # on the FEM written every 5e-5 s at a step-converged 1.25e-5 s (at the 5e-5 s step
    # the first row after the 95 V switch is 4.0 % of the x_eddy peak off,
    # docs/validation.md "Step-converged profiles"), 16 ms recovery, replay: the cells
    # fitted without the held 95 V runs (output every 1e-4 s) miss x_eddy by 11.2 % of
    # the peak, at 16.10 ms, 0.1 ms after the switch; the shipped cells by 4.9 % in the
    # 0.5 ms after the switch (6.0 % trained at the 5e-5 s step), their worst row (8.9 %)
    # is the one at the return to contact. Asserted: the old cells' worst row right after
    # the switch, the shipped cells 4 points better there (measured 6.3) and their worst
    # row at the contact
    before = tmp_path / "fem_solid_before.toml"
    before.write_text(
        "[eddy]\nR_e = [953834.71, 93466.6697, 49884.6891, 14446.2471, 7029.78281, 1788.53821]\n"
        "G_e = [29.2336998, 29.5730845, 98.5179555, 209.896999, 468.051808, 636.650676]\n"
        'cell_flux = "armature"\n'
    )
    fine = fem_curves(
        PROFILES["recovery_16ms"], "solid", extra=("solver.step=1.25e-5", "run.output_interval=5e-5")
    )
    t = fine["time"]
    t_contact = t[np.nonzero((t > 0.016) & (fine["x"] <= 0.0))[0][0]]
    switch = (t >= 0.016) & (t <= 0.0165)
    got = {}
    for key, cells in (("shipped", None), ("before", before)):
        (row,) = val.validate_profile(
            "recovery_16ms", "solid", ("table+cells",), ("replay",), fem=fine, cells=cells
        )
        xe = row.curves["fem"]["x_eddy"]
        err = np.abs(row.curves["lumped"]["x_eddy"] - xe) / np.abs(xe[t >= 0.005]).max()
        err = np.where(t >= 0.005, err, 0.0)
        got[key] = (float(err[switch].max()), float(t[np.argmax(err)]))
    assert 0.016 < got["before"][1] <= 0.0165, got
    assert got["shipped"][0] < got["before"][0] - 0.04, got
    assert got["shipped"][1] >= t_contact, got


def test_a_refitted_calibration_replaces_the_shipped_cells(tmp_path):
    # validate_profile(cells=...): the table coil takes that file's cells. The shipped file
    # given explicitly is the default to the bit; the 2 cells the current criterion alone
    # picked for the partial armature (shipped before the x_eddy weight) miss the x_eddy
    # bound on the 8 ms recovery as measured then (29.4 % of the peak), the 5 cells meet it
    old = tmp_path / "fem_partial_2cells.toml"
    old.write_text(
        '[eddy]\nR_e = [48018.2969, 5529.51954]\nG_e = [45.9712772, 85.6779892]\ncell_flux = "armature"\n'
    )
    got = {}
    for key, cells in (("default", None), ("same", val.CELLS["partial"]), ("old", old)):
        (row,) = val.validate_profile("recovery_8ms", "partial", ("table+cells",), ("replay",), cells=cells)
        got[key] = row.metrics
    same = got["same"].keys() == got["default"].keys() and all(
        np.array_equal(got["same"][k], got["default"][k], equal_nan=True) for k in got["default"]
    )
    assert same and got["default"]["x_eddy_over_peak"] < 0.05
    assert got["old"]["x_eddy_over_peak"] == pytest.approx(0.294, abs=0.005)


def test_inductor_junction_row_is_left_out_and_the_flux_rule_follows_the_fem():
    # the inductor's flux junction jumps i and psi at 12 ms; the FEM's row there is the
    # state before the junction, the coupled reference's the state after it. Compared, that
    # one row gave x_eddy 1085 % of the FEM's peak and i NRMSE 9.4 % (solid, cells on the
    # armature flux); left out, measured with the cells fitted with the held 95 V runs on
    # the step-converged FEM (2.5 us fastest cell): coupled x_eddy 5.22 %, i NRMSE 1.04 %,
    # psi NRMSE 0.08 %; replay x_eddy 4.65 %, i NRMSE 0.20 % (the same within 0.03 points
    # with the 5e-5 s training; the cells before the held runs: 9.6 / 9.7 %, the miss on the
    # row after the junction, docs/validation.md). Bounds 1.5 x measured (the jump row back
    # in the coupled metrics is 75 x the x_eddy bound)
    got = val.validate_profile("recovery_ind_flux_12ms", "solid", ("table+cells",))
    rows = {r.mode: r.metrics for r in got}
    for mode, xe, i_n in (("replay", 0.07, 0.003), ("coupled", 0.079, 0.0158)):
        m = rows[mode]
        assert m["x_eddy_over_peak"] < xe and m["i_nrmse"] < i_n, (mode, m)
    assert rows["coupled"]["psi_nrmse"] < 0.0013, rows["coupled"]


@pytest.mark.slow
@pytest.mark.parametrize("profile", NEW)
def test_coupled_calibrated_coils_on_the_new_profiles(profile):
    # coupled (the monolithic reference with the FEM case's load, mass and activation),
    # step-converged FEM profiles. Measured: V_rms / dip <= 0.70 % (solid, contact at 1100
    # ohm), 0.33 % laminated, 0.39 % partial; x NRMSE <= 1.03 % (solid recovery at 8 ms:
    # the return to contact), 0.49 % laminated, 0.73 % partial; the same held verdict
    # everywhere. Bounds 1.5 x measured.
    for variant, v_bound, x_bound in (
        ("laminated", 0.005, 0.0075),
        ("partial", 0.006, 0.011),
        ("solid", 0.0105, 0.0155),
    ):
        # the capacitor and inductor recoveries: laminated here (solid, with the energy
        # junction the cells' frozen-eddy energy split differs: docs/validation.md)
        if variant not in PROFILES[profile].variants or (profile in CIRCUITS and variant != "laminated"):
            continue
        coil = "table" if variant == "laminated" else "table+cells"
        (row,) = val.validate_profile(profile, variant, (coil,), ("coupled",))
        m = row.metrics
        assert m["held_same"], m
        assert m["V_rms_over_dip"] < v_bound, m
        assert m["x_nrmse"] < x_bound, m
        assert math.isfinite(m["t_alarm_s"]) and m["t_alarm_s"] <= val.BOUNDS["t_alarm_s"], m


@pytest.mark.slow
def test_every_stored_fem_profile_regenerates(tmp_path):
    # the solid armature's 7 stored curves of the profiles without a capacitor or inductor
    # (the variant with eddy currents: its curves use every term of the moving solver; the
    # 21 at 5e-5 s take 87 s on the loaded 2-core machine, these about a third) and the
    # laminated capacitor and inductor recoveries, rerun into tmp_path and compared as above
    plain = [n for n in NEW if n not in CIRCUITS]
    paths = regenerate(plain, tmp_path, log=lambda s: None, variants=("solid",))
    paths += regenerate(CIRCUITS, tmp_path, log=lambda s: None, variants=("laminated",))
    for path in paths:
        stem = path.stem.rsplit("_", 1)
        new, old = read_results(path), read_results(stored_path(PROFILES[stem[0]], stem[1]))
        for k in STORED_COLUMNS:
            assert np.abs(new[k] - old[k]).max() <= 1e-6 * max(np.ptp(old[k]), 1e-30), (path.name, k)
