"""The exported SSP file: FMPy reads and validates it, and fmpy.ssp.simulate_ssp on it
reproduces our Jacobi master (run with simulate_ssp's conventions, compat="fmpy-ssp")."""

import numpy as np
import pytest

from cosim.master import cosimulate, fmu_paths
from cosim.scenario import load_scenario
from cosim.ssp import PARAMETERS, export_ssp
from cosim.thesis_data import DATA

OVER = ["run.stop_time=0.12", "cosim.coupling=jacobi"]


@pytest.mark.parametrize("restore", ["current", "flux"])   # the flux rule lives in the circuit FMU
def test_simulate_ssp_equals_jacobi_master(fmu_dir, tmp_path, restore):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssd, read_ssv

    sc = load_scenario(DATA / "scenarios" / "ul1034_35in.toml", OVER + [f"circuit.restore={restore}"])
    fmus = fmu_paths(fmu_dir)
    ssp = export_ssp(sc, fmus, tmp_path / "lock.ssp")
    ssd = read_ssd(str(ssp))            # validates against the SSP 1.0 schema
    assert [c.name for c in ssd.system.elements] == ["load", "detector", "coil", "circuit"]
    params = read_ssv(str(ssp), PARAMETERS)
    r = simulate_ssp(str(ssp), stop_time=0.12, step_size=1e-4, parameter_set=params)
    co = cosimulate(sc, fmus, compat="fmpy-ssp")
    n = len(r)
    assert n >= 1199
    # simulate_ssp's row k holds the values at the end of step k
    for k in ("coil.i", "coil.x", "coil.psi", "coil.q", "load.F_ex", "circuit.mode", "detector.alarm",
              "detector.t_alarm", "circuit.t_act", "circuit.t_restore"):
        a, b = np.asarray(r[k], dtype=float), co.columns[k][1:n + 1]
        assert np.array_equal(a, b), k
    assert co.summary["t_detect"] == pytest.approx(0.089)
