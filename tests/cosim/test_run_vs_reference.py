"""`selfsense run` (FMUs, default step and coupling) against `selfsense reference` on
every shipped scenario: i, x and V_sens within 0.5 % of their range (tolerance band of
two communication steps in time, where the mode changes fall), detection time within
one detector sample, the same mode sequence and the same outcome; and at half the
step, i, x and V_sens up to the restoration within 1e-6 of their size (max norm)."""

import numpy as np
import pytest

from cosim.agreement import relative_band_error
from cosim.master import cosimulate
from cosim.reference import simulate
from cosim.scenario import load_scenario
from cosim.thesis_data import DATA

SCENARIOS = sorted(p.stem for p in (DATA / "scenarios").glob("*.toml"))
TOL = 0.005  # 0.5 % of the signal's range (our acceptance figure)
# Up to the restoration both engines switch at the same instants (the alarm samples),
# so what is left is the solvers' tolerances (1e-10 / 1e-9) and the third-order
# coupling of F_ex (its Taylor polynomial over the step): measured up to 5.9e-6 at the
# default 1e-4 s on the UL 1034 cases that return to contact (ul1034_35in_solid), 7.4e-7
# at 5e-5 s (the factor 8 of H^3; the table scenarios 3.0e-7), <= 3e-8 elsewhere.
TIGHT, H_TIGHT = 1e-6, 5e-5


def rel(a, b):
    """Max-norm error of ``a`` relative to the size of ``b``."""
    return float(np.max(np.abs(np.asarray(a) - b)) / np.max(np.abs(b)))


def modes(m):
    m = np.asarray(m)
    return [int(v) for j, v in enumerate(m) if j == 0 or v != m[j - 1]]


@pytest.mark.parametrize("name", SCENARIOS)
def test_cosim_agrees_with_reference(name, fmu_dir):
    sc = load_scenario(DATA / "scenarios" / f"{name}.toml")
    ref, co = simulate(sc), cosimulate(sc, fmu_dir)
    H = sc["cosim"]["step"]
    assert np.allclose(co.time, ref.time, atol=1e-12)
    errs = {
        q: relative_band_error(ref.time, ref.columns[q], co.columns[f"coil.{q}"], tau=2 * H)
        for q in ("i", "x", "V_sens")
    }
    assert max(errs.values()) <= TOL, errs
    rs, cs = ref.summary, co.summary
    if rs["t_detect"] is None:
        assert cs["t_detect"] is None
    else:
        assert abs(cs["t_detect"] - rs["t_detect"]) <= sc["detector"]["T_s"] + 1e-12
    assert modes(co.columns["circuit.mode"]) == modes(ref.columns["mode"])
    assert cs["held"] == rs["held"]
    for k in ("t_activate", "t_safe"):  # mode changes fall on the grid, at most 2 H late
        if rs[k] is None:
            assert cs[k] is None
        else:
            assert -1e-12 <= cs[k] - rs[k] <= 2 * H + 1e-12, (k, cs[k], rs[k])
    # the restoration lands on the grid (up to 2 H late), so compare up to it
    fine = cosimulate(load_scenario(DATA / "scenarios" / f"{name}.toml", [f"cosim.step={H_TIGHT}"]), fmu_dir)
    u = ref.time < (np.inf if rs["t_safe"] is None else rs["t_safe"] - 1e-12)
    tight = {q: rel(fine.columns[f"coil.{q}"][u], ref.columns[q][u]) for q in ("i", "x", "V_sens")}
    if np.max(np.abs(ref.columns["x"][u])) == 0.0:  # never left contact
        tight.pop("x")
    assert max(tight.values()) <= TIGHT, tight


def test_cli_run_and_reference_files_agree(cli, fmu_dir, tmp_path):
    from cosim.results import read_results

    path = DATA / "scenarios" / "lab_weights.toml"
    over = ["--set", "run.stop_time=0.16", "--no-plot"]
    assert cli("reference", path, "--out", tmp_path / "ref", *over)[0] == 0
    assert cli("run", path, "--out", tmp_path / "run", "--fmus", fmu_dir, *over)[0] == 0
    ref, co = read_results(tmp_path / "ref" / "results.csv"), read_results(tmp_path / "run" / "results.csv")
    for q in ("i", "x", "V_sens"):
        assert relative_band_error(ref["time"], ref[q], co[f"coil.{q}"], tau=2e-4) <= TOL, q


@pytest.mark.parametrize("table", ["tables_bh.csv"])
def test_cosim_with_the_table_coil_agrees_with_reference(table, fmu_dir):
    # the UL 1034 scenario on the B-H table coil (saturation), both engines: the same
    # acceptance as the analytic coil above (the linear table is a shipped scenario,
    # ul1034_35in_table, checked with the others)
    sc = load_scenario(
        DATA / "scenarios" / "ul1034_35in.toml",
        ["coil.model=table", f"coil.table={DATA / 'fem' / table}", "coil.x0=1.26e-5"],
    )
    ref, co = simulate(sc), cosimulate(sc, fmu_dir)
    H = sc["cosim"]["step"]
    moved = np.ptp(ref.columns["x"]) > 1e-9  # B-H: 254 N of hold, the ram does not open it
    errs = {
        q: relative_band_error(ref.time, ref.columns[q], co.columns[f"coil.{q}"], tau=2 * H)
        for q in ("i", "x", "V_sens")
        if q != "x" or moved
    }
    assert max(errs.values()) <= TOL, errs
    if not moved:
        assert np.max(np.abs(co.columns["coil.x"])) < 1e-9
    assert moved == (table == "tables_linear.csv")
    assert co.summary["held"] == ref.summary["held"]
    assert modes(co.columns["circuit.mode"]) == modes(ref.columns["mode"])
