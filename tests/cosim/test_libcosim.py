"""libcosim as a second, independent master: every shipped scenario exported by
``selfsense run --ssp``, run by libcosim's own SSP loader (component parameter bindings)
and fixed-step algorithm, against ``selfsense run`` with Jacobi coupling; and every FMU
alone on its DefaultExperiment with default start values.

libcosim's fixed-step algorithm passes no input derivatives, so the reference is our
Jacobi master with ``compat="libcosim"`` (the same run without the load's output
derivatives on the coil's ``F_ex``). For the scenarios with a step load those
derivatives are 0 and ``selfsense run``'s own results.csv is that reference; the UL 1034
ram's force varies within a step and there the derivatives change the run by the O(H)
hold error (docs/cosim.md).

libcosim samples the outputs at the end of each step before it passes the new inputs;
our master records after. Outputs with declared direct feedthrough (ModelStructure)
therefore differ at the communication points where one of their inputs changed, by that
change: those samples are left out, per output, from the declared dependencies. For the
same reason libcosim hands the detector the coil's ``V_sens`` from before a mode change
of the drive (``V_sens`` depends directly on it), where our master propagates the drive
first: the detector's ``g`` and ``y`` are compared up to the first mode change (its
alarm is latched by then; ``alarm`` and ``t_alarm`` are compared throughout).
"""

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("libcosimpy")

from fmpy import read_model_description  # noqa: E402
from libcosim_runner import run_alone, run_ssp  # noqa: E402

from cosim.fmu_system import lock_system  # noqa: E402
from cosim.master import RECORD, cosimulate, fmu_paths, grid  # noqa: E402
from cosim.results import read_results  # noqa: E402
from cosim.scenario import load_scenario  # noqa: E402
from cosim.thesis_data import DATA  # noqa: E402
from fmus.build import MODELS  # noqa: E402

SCENARIOS = sorted(p.stem for p in (DATA / "scenarios").glob("*.toml"))
DRIVE = {"V_th", "R_th", "L_th", "S_th", "i_join"}  # circuit outputs, constant within a mode
# 1e-9 relative to the signal's largest magnitude: both masters call the same FMU binary
# with the same inputs; what differs is libcosim's clock (integer ns, passed as
# n * 1e5 ns * 1e-9) against ours (n H), which moves the coil's events by rounding only
RTOL = 1e-9
# with the solid armature's calibrated cells (the table coil's fastest 2.5 us, the analytic
# coil's 8 us, far below the 100 us communication step) the coil's Dormand-Prince solver
# can run at its stability limit, and that rounding also changes its accepted steps: the
# two runs then differ by its own tolerance (rtol 1e-9 per step) accumulated over the run;
# measured of each column's largest value: ul1034_35in_solid x_eddy 2.4e-7, P_eddy 1.4e-7,
# i 2.9e-9; ul1034_35in_solid_table P_eddy 1.3e-9, x_eddy 6.0e-10 (1.8e-6 on P_eddy with the
# cells before, fastest 2.8 us, when this was 3e-6). A wiring or parameter difference
# between the two masters is O(1)
RTOL_CELLS = 1e-6


@pytest.mark.parametrize("name", MODELS)
def test_every_fmu_runs_its_default_experiment_in_libcosim(fmu_dir, name):
    de = read_model_description(str(Path(fmu_dir) / f"{name}.fmu")).defaultExperiment
    assert run_alone(Path(fmu_dir) / f"{name}.fmu", name, float(de.stepSize), float(de.stopTime))


def _types(fmus):
    out = {}
    for inst, names in RECORD.items():
        md = read_model_description(str(fmus[inst]), validate=False)
        typ = {v.name: v.type for v in md.modelVariables}
        out.update({f"{inst}.{v}": typ[v] for v in names})
    return out


def _masks(sc, fmus, ref):
    """Per column, the rows at which one of its direct-feedthrough inputs changed."""
    source = {f"{c.dst[0]}.{c.dst[1]}": f"{c.src[0]}.{c.src[1]}" for c in lock_system(sc).connections}
    mode = np.r_[False, np.diff(ref["circuit.mode"]) != 0]
    masks = {}
    for inst in RECORD:
        md = read_model_description(str(fmus[inst]), validate=False)
        for u in md.outputs:
            col = f"{inst}.{u.variable.name}"
            m = np.zeros(len(mode), dtype=bool)
            for d in u.dependencies:
                src = source[f"{inst}.{d.name}"]
                if src.split(".")[1] in DRIVE and src.startswith("circuit."):
                    m |= mode
                elif src in ref:
                    m |= np.r_[False, np.diff(ref[src]) != 0]
                else:
                    m |= True
            masks[col] = m
    after = np.cumsum(mode) > 0
    for col in ("detector.g", "detector.y"):
        masks[col] = masks[col] | after
    return masks


@pytest.mark.parametrize("name", SCENARIOS)  # about 1 s each
def test_libcosim_ssp_loader_matches_selfsense_run(cli, fmu_dir, tmp_path, name):
    scenario = DATA / "scenarios" / f"{name}.toml"
    code, _, err = cli(
        "run",
        scenario,
        "--fmus",
        fmu_dir,
        "--ssp",
        tmp_path / "lock.ssp",
        "--out",
        tmp_path / "run",
        "--no-plot",
        "--set",
        "cosim.coupling=jacobi",
    )
    assert code == 0, err
    sc = load_scenario(scenario, ["cosim.coupling=jacobi"])
    fmus = fmu_paths(fmu_dir)
    H, n_steps, every = grid(sc)
    ref = cosimulate(sc, fmus, compat="libcosim").columns
    if sc["load"]["kind"] != "ul1034":  # no load derivatives: selfsense run is the reference itself
        run = read_results(tmp_path / "run" / "results.csv")
        for k, col in ref.items():
            # results.csv keeps 10 significant digits: at most 5e-10 relative per value
            assert np.allclose(run[k], col, rtol=5e-10, atol=0, equal_nan=True), k
    types = _types(fmus)
    lc = run_ssp(tmp_path / "lock.ssp", H, n_steps, types)
    masks = _masks(sc, fmus, ref)
    compared = []
    for k in types:
        got, want = lc[k][every - 1 :: every], ref[k][1:]
        keep = ~masks[k][1:]
        if not keep.any():
            continue  # e.g. E_supply, P_supply: their inputs (q, i) change at every step
        scale = max(np.max(np.abs(want)), 1e-300)
        rtol = RTOL_CELLS if sc["coil"]["eddy"] == "calibration" else RTOL
        assert np.max(np.abs(got[keep] - want[keep])) <= rtol * scale, k
        compared.append(k)
    states = {
        "coil.x",
        "coil.v",
        "coil.q",
        "coil.psi",
        "coil.phi",
        "coil.i",
        "coil.E_eddy",
        "circuit.mode",
        "detector.alarm",
        "detector.y",
        "load.F_ex",
    }
    assert states <= set(compared)
    # event times: the same communication point (libcosim's is n * H in integer ns)
    for k in ("circuit.t_act", "circuit.t_restore", "detector.t_alarm"):
        assert lc[k][-1] == pytest.approx(ref[k][-1], rel=1e-12, abs=0), k
    assert np.array_equal(lc["circuit.mode"][every - 1 :: every], ref["circuit.mode"][1:])
