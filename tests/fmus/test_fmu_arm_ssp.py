"""The arm system exported as SSP: FMPy reads and validates it, and fmpy.ssp.simulate_ssp
on it equals, bit for bit, the same loop written on the raw FMI calls
(tests/fmus/arm_master.like_simulate_ssp): the export carries the system and its
parameters (the accuracy of the co-simulation itself is test_fmu_arm_cosim.py's)."""

import numpy as np
from arm_master import like_simulate_ssp

from cosim.arm_case import DATA, load_case
from cosim.arm_ssp import PARAMETERS, export_arm_ssp
from cosim.arm_system import system_from_case


def test_simulate_ssp_runs_the_exported_system(arm_fmu_paths, tmp_path):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssd, read_ssv

    case = load_case(DATA / "arm" / "ch4_pd.toml", ["run.stop_time=1.0"])
    system = system_from_case(case)
    ssp = export_arm_ssp(system, arm_fmu_paths, tmp_path / "arm.ssp")
    ssd = read_ssd(str(ssp))  # validates against the SSP 1.0 schema
    assert sorted(c.name for c in ssd.system.elements) == ["controller", "plant"]
    params = read_ssv(str(ssp), PARAMETERS)
    assert not any(p.type == "Boolean" and not p.value for p in params.parameters)
    H = 2.5e-4
    r = simulate_ssp(str(ssp), stop_time=1.0, step_size=H, parameter_set=params)
    ours = like_simulate_ssp(arm_fmu_paths, system, H, len(r))
    assert len(r) >= 4000
    for k in ("plant.q1", "plant.q4", "plant.qd2", "controller.u1", "controller.u4"):
        assert np.array_equal(np.asarray(r[k], dtype=float), ours[k]), k
