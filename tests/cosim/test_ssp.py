"""The exported SSP file: FMPy reads and validates it, and fmpy.ssp.simulate_ssp on it
reproduces our Jacobi master (run with simulate_ssp's conventions, compat="fmpy-ssp")."""

import zipfile
from pathlib import Path

import numpy as np
import pytest

from cosim.master import cosimulate, fmu_paths
from cosim.scenario import load_scenario
from cosim.ssp import export_ssp, fmpy_parameter_set
from cosim.thesis_data import DATA

OVER = ["run.stop_time=0.12", "cosim.coupling=jacobi"]


@pytest.mark.parametrize("restore", ["current", "flux"])  # the flux rule lives in the circuit FMU
def test_simulate_ssp_equals_jacobi_master(fmu_dir, tmp_path, restore):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssd

    sc = load_scenario(DATA / "scenarios" / "ul1034_35in.toml", OVER + [f"circuit.restore={restore}"])
    fmus = fmu_paths(fmu_dir)
    ssp = export_ssp(sc, fmus, tmp_path / "lock.ssp")
    ssd = read_ssd(str(ssp))  # validates against the SSP 1.0 schema
    assert [c.name for c in ssd.system.elements] == ["load", "detector", "coil", "circuit"]
    params = fmpy_parameter_set(ssp)
    r = simulate_ssp(str(ssp), stop_time=0.12, step_size=1e-4, parameter_set=params)
    co = cosimulate(sc, fmus, compat="fmpy-ssp")
    n = len(r)
    assert n >= 1199
    # simulate_ssp's row k holds the values at the end of step k
    for k in (
        "coil.i",
        "coil.x",
        "coil.psi",
        "coil.q",
        "load.F_ex",
        "circuit.mode",
        "detector.alarm",
        "detector.t_alarm",
        "circuit.t_act",
        "circuit.t_restore",
    ):
        a, b = np.asarray(r[k], dtype=float), co.columns[k][1 : n + 1]
        assert np.array_equal(a, b), k
    assert co.summary["t_detect"] == pytest.approx(0.089)


SCHEMAS = Path(__file__).parents[1] / "data" / "ssp-1.0"


def test_export_validates_against_the_ssp_1_0_schemas_with_component_bindings(fmu_dir, tmp_path):
    from fmpy import read_model_description
    from lxml import etree

    sc = load_scenario(DATA / "scenarios" / "activation_inductor.toml")
    fmus = fmu_paths(fmu_dir)
    ssp = export_ssp(sc, fmus, tmp_path / "lock.ssp")
    ssd_schema = etree.XMLSchema(file=str(SCHEMAS / "SystemStructureDescription.xsd"))
    ssv_schema = etree.XMLSchema(file=str(SCHEMAS / "SystemStructureParameterValues.xsd"))
    ns = {
        "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
        "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    }
    with zipfile.ZipFile(ssp) as z:
        ssd = etree.fromstring(z.read("SystemStructure.ssd"))
        ssd_schema.assertValid(ssd)
        # bindings at the components (what libcosim's loader applies), none at the system
        assert ssd.findall("ssd:System/ssd:ParameterBindings", ns) == []
        for comp in ssd.findall("ssd:System/ssd:Elements/ssd:Component", ns):
            name = comp.get("name")
            (binding,) = comp.findall("ssd:ParameterBindings/ssd:ParameterBinding", ns)
            ssv = etree.fromstring(z.read(binding.get("source")))
            ssv_schema.assertValid(ssv)
            md = read_model_description(str(fmus[name]), validate=False)
            causality = {v.name: v.causality for v in md.modelVariables}
            names = [p.get("name") for p in ssv.findall("ssv:Parameters/ssv:Parameter", ns)]
            assert names and all(causality.get(n) in ("parameter", "input") for n in names), (name, names)
            if name == "coil":
                assert {"N", "V_th", "R_th"} <= set(names)
