"""The FMI 3.0 builds (``build_fmu(..., fmi_version=3)``, ``selfsense fmus build --fmi 3``)
as an FMI 3.0 tool sees them, and against the FMI 2.0 builds of the same models.

Oracles: the official FMI 3.0 schemas (shipped by FMPy) and C headers (fmi3Functions.h,
shipped by FMPy), FMPy's validator and ``simulate_fmu``, and the FMI 2.0 FMUs. The model
code is the same object code in both versions and the FMI 3.0 layer passes the doubles
through unchanged, so the outputs must agree bit for bit (``np.array_equal``, not a
tolerance) on the same inputs.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu
from fmu_master import LOCK_CONNECTIONS, Slave, cosimulate, run
from fmu_master3 import Slave3

from fmus.build import ALL_MODELS, MODELS, build_fmu, compiler
from fmus.generate3 import fmi3_value_reference
from fmus.spec import load_spec

FMPY = Path(__import__("fmpy").__file__).parent
SCHEMA = FMPY / "schema" / "fmi3"
HEADERS = FMPY / "c-code"
DATA = Path(__file__).parents[2] / "data" / "scenarios"
TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}


@pytest.fixture(scope="module")
def fmu2_all(fmu_paths, arm_fmu_paths):
    return {**fmu_paths, **arm_fmu_paths}


@pytest.mark.parametrize("name", ALL_MODELS)
def test_fmpy_validator_reports_no_problem(fmu3_paths, name):
    md = read_model_description(str(fmu3_paths[name]))
    assert md.fmiVersion == "3.0" and md.coSimulation is not None and md.modelExchange is None
    assert validate_fmu(str(fmu3_paths[name])) == []


@pytest.mark.parametrize("name", ALL_MODELS)
def test_xml_valid_against_the_fmi3_schemas(fmu3_paths, name):
    from lxml import etree

    with zipfile.ZipFile(fmu3_paths[name]) as zf:
        md = etree.fromstring(zf.read("modelDescription.xml"))
        bd = etree.fromstring(zf.read("sources/buildDescription.xml"))
    for doc, xsd in ((md, "fmi3ModelDescription.xsd"), (bd, "fmi3BuildDescription.xsd")):
        schema = etree.XMLSchema(etree.parse(str(SCHEMA / xsd)))
        assert schema.validate(doc), schema.error_log


@pytest.mark.parametrize("name", ALL_MODELS)
def test_same_interface_as_the_fmi2_build(fmu3_paths, fmu2_all, name):
    """Every FMI 2.0 variable is in the FMI 3.0 description with the same attributes, the
    value reference of fmus.generate3, and the same declared output dependencies."""
    md2 = read_model_description(str(fmu2_all[name]))
    md3 = read_model_description(str(fmu3_paths[name]))
    spec = load_spec(name)
    v3 = {v.name: v for v in md3.modelVariables}
    assert v3["time"].causality == "independent" and v3["time"].valueReference == 0
    assert len(md3.modelVariables) == len(md2.modelVariables) + 1
    assert len({v.valueReference for v in md3.modelVariables}) == len(md3.modelVariables)  # unique
    for a in md2.modelVariables:
        b = v3[a.name]
        assert b.type == TYPES[a.type]
        assert b.valueReference == fmi3_value_reference(spec, spec.by_name(a.name))
        for attr in ("causality", "variability", "initial", "start", "min", "max", "unit", "description"):
            assert getattr(a, attr) == getattr(b, attr), (a.name, attr)
    deps2 = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md2.outputs}
    deps3 = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md3.outputs}
    assert deps2 == deps3
    assert [u.variable.name for u in md3.initialUnknowns] == [u.variable.name for u in md2.initialUnknowns]
    e2, e3 = md2.defaultExperiment, md3.defaultExperiment
    assert (e2.startTime, e2.stopTime, e2.stepSize) == (e3.startTime, e3.stopTime, e3.stepSize)
    assert md3.coSimulation.maxOutputDerivativeOrder == md2.coSimulation.maxOutputDerivativeOrder
    assert md3.guid == md2.guid  # the instantiation token is the FMI 2.0 GUID


def _sources(fmu, dest):
    with zipfile.ZipFile(fmu) as zf:
        for n in zf.namelist():
            if n.startswith("sources/"):
                zf.extract(n, dest)
    return dest / "sources"


@pytest.mark.skipif(compiler() is None, reason="needs a C compiler")
def test_layer_compiles_against_the_official_fmi3_header(fmu3_paths, tmp_path):
    """fmi3.c with fmus' own fmi3.h replaced by the standard's fmi3Functions.h: a definition
    whose signature differs from the standard's declaration is a compile error."""
    src = _sources(fmu3_paths["coil"], tmp_path)
    (src / "fmi3.h").write_text('#include "fmi3Functions.h"\n')
    cmd = [compiler(), "-std=c99", "-Wall", "-Wextra", "-Werror", "-fsyntax-only", "-DSELFSENSE_FMI3"]
    res = subprocess.run(
        [*cmd, f"-I{HEADERS}", f"-I{src}", str(src / "fmi3.c")], capture_output=True, text=True
    )
    assert res.returncode == 0, res.stderr


@pytest.mark.skipif(not shutil.which("nm") or compiler() is None, reason="needs nm (binutils)")
def test_exports_exactly_the_functions_of_the_standard(fmu3_paths, tmp_path):
    """The shared library exports every function fmi3Functions.h declares and nothing
    else (the runtime's FMI 2.0 entry points stay internal)."""
    declared = set(re.findall(r"fmi3\w+TYPE\s+(fmi3\w+);", (HEADERS / "fmi3Functions.h").read_text()))
    assert len(declared) > 70
    with zipfile.ZipFile(fmu3_paths["load"]) as zf:
        lib = [n for n in zf.namelist() if n.startswith("binaries/") and not n.endswith("/")][0]
        (tmp_path / "lib.so").write_bytes(zf.read(lib))
    res = subprocess.run(
        ["nm", "-D", "--defined-only", str(tmp_path / "lib.so")], capture_output=True, text=True
    )
    exported = {line.split()[-1] for line in res.stdout.splitlines() if line.split()[-2] in "TtWw"}
    assert exported == declared


@pytest.mark.parametrize("name", ALL_MODELS)
def test_default_experiment_bitwise_as_fmi2(fmu3_paths, fmu2_all, name):
    """fmpy.simulate_fmu runs each FMU's DefaultExperiment with its default start values:
    every output of the FMI 3.0 build equals the FMI 2.0 build's, bit for bit."""
    a = simulate_fmu(str(fmu2_all[name]))
    b = simulate_fmu(str(fmu3_paths[name]))
    assert a.dtype.names == b.dtype.names and len(a) == len(b) > 10
    for n in a.dtype.names:
        assert np.array_equal(a[n], b[n]), n


# inputs of each lock FMU alone: time functions that move it through its modes
ALONE = {
    "coil": (
        {
            "V_th": lambda t: 12.0 if t < 0.01 else -3.0,
            "R_th": 2.0,
            "F_ex": lambda t: 400.0 * np.sin(300 * t),
        },
        ["i", "x", "v", "phi", "psi", "f_m", "V_sens", "q", "W_mag"],
    ),
    "circuit": (
        {"i": lambda t: 0.3 + 2.0 * t, "alarm": lambda t: t > 0.004, "t_alarm": 0.004},
        ["V_th", "R_th"],
    ),
    "detector": ({"V_sens": lambda t: 1.0 + 0.5 * (t > 0.05)}, ["g", "y", "alarm", "t_alarm"]),
    "load": ({}, ["F_ex"]),
}


@pytest.mark.parametrize("name", MODELS)
def test_raw_api_alone_bitwise_as_fmi2(fmu3_paths, fmu_paths, name):
    """One FMU driven alone through FMPy's raw FMI 3.0 API (FMU3Slave: setFloat64/
    setBoolean, fmi3DoStep, getFloat64/getInt32/getBoolean) and through FMI 2.0 with the
    same time-varying inputs: identical outputs at every communication point."""
    inputs, outs = ALONE[name]
    md = read_model_description(str(fmu3_paths[name]))
    outs = [o for o in outs if o in {v.name for v in md.modelVariables}]
    params = {"kind": 3} if name == "load" else None
    t2, r2 = run(fmu_paths[name], 0.02, 1e-4, outs, params=params, inputs=inputs)
    t3, r3 = run(fmu3_paths[name], 0.02, 1e-4, outs, params=params, inputs=inputs, slave=Slave3)
    assert np.array_equal(t2, t3)
    for o in outs:
        assert np.array_equal(r2[o], r3[o]), o
    assert any(np.ptp(r3[o]) > 0 for o in outs)  # the run is not trivially constant


def test_load_table_from_the_resources_folder(fmu3_paths, fmu_paths):
    """A relative table file is read from the resources path FMI 3.0 passes as a native
    folder (the FMI 2.0 build gets a file:// URI): the same force."""
    params = {"kind": 2, "file": "example_table.csv"}
    _, r2 = run(fmu_paths["load"], 0.05, 1e-3, ["F_ex"], params=params)
    _, r3 = run(fmu3_paths["load"], 0.05, 1e-3, ["F_ex"], params=params, slave=Slave3)
    assert np.ptp(r3["F_ex"]) > 0 and np.array_equal(r2["F_ex"], r3["F_ex"])


def test_output_derivatives_as_fmi2(fmu3_paths, fmu_paths):
    """fmi3GetOutputDerivatives of the load's F_ex (orders 1, 2) equals FMI 2.0's
    fmi2GetRealOutputDerivatives at every point of a UL 1034 impact."""
    s2, s3 = Slave(fmu_paths["load"], params={"kind": 3}), Slave3(fmu3_paths["load"], params={"kind": 3})
    vr2, vr3 = s2.vars["F_ex"].valueReference, s3.vars["F_ex"].valueReference
    seen = []
    for _ in range(300):
        d2 = s2.fmu.getRealOutputDerivatives([vr2, vr2], [1, 2])
        d3 = s3.fmu.getOutputDerivatives([vr3, vr3], [1, 2])
        assert d2 == d3
        seen.append(d3[0])
        s2.step(1e-4)
        s3.step(1e-4)
    assert np.ptp(seen) > 0
    s2.free()
    s3.free()


@pytest.mark.parametrize("name", ["coil", "detector", "arm_plant", "arm_controller"])
def test_state_rollback_and_serialization(fmu3_paths, name):
    """fmi3GetFMUState/SetFMUState restore a step bit for bit; a serialized state
    deserialized into a fresh instance continues exactly as the original."""
    h = load_spec(name).step_size
    a = Slave3(fmu3_paths[name], name="a")
    outs = [v.name for v in a.md.modelVariables if v.causality == "output" and v.type == "Float64"]
    for _ in range(20):
        a.step(h)
    state = a.fmu.getFMUState()
    blob = a.fmu.serializeFMUState(state)
    ref = []
    for _ in range(20):
        a.step(h)
        ref.append(a.get(*outs))
    a.fmu.setFMUState(state)
    a.t = 20 * h
    again = []
    for _ in range(20):
        a.step(h)
        again.append(a.get(*outs))
    assert again == ref
    b = Slave3(fmu3_paths[name], name="b")
    state_b = b.fmu.deserializeFMUState(blob)
    b.fmu.setFMUState(state_b)
    assert b.get("time") == [20 * h]  # the FMU's time is t_base + n h, not a running sum
    b.t = 20 * h
    cont = []
    for _ in range(20):
        b.step(h)
        cont.append(b.get(*outs))
    assert cont == ref
    assert b.get("time") == [40 * h]
    for s, st in ((a, state), (b, state_b)):
        s.fmu.freeFMUState(st)
        s.free()


def test_misuse_is_refused_with_fmi3_names(fmu3_paths):
    """Wrong calls return fmi3Error, log one message in FMI 3.0 terms and change nothing."""
    path = fmu3_paths["coil"]
    with pytest.raises(Exception, match="instantiate"):
        Slave3(path, token="{00000000-0000-0000-0000-000000000000}", initialize=False)
    with pytest.raises(Exception, match="instantiate"):
        Slave3(path, event_mode=True, initialize=False)
    s = Slave3(path)
    vr = {n: v.valueReference for n, v in s.vars.items()}
    x0 = s.get("x")
    cases = [
        (lambda: s.fmu.setFloat64([vr["x"]], [1.0]), "x is an output"),
        (lambda: s.fmu.setFloat64([vr["time"]], [1.0]), "independent variable"),
        (lambda: s.fmu.setFloat64([vr["R_c"]], [2.0]), "fmi3ExitInitializationMode"),  # fixed parameter
        (lambda: s.fmu.getFloat64([9999]), "value reference 9999"),
        (lambda: s.fmu.getInt32([vr["x"]]), "not a variable of this type"),
        (lambda: s.fmu.getFloat32([vr["x"]]), "no fmi3Float32 variables"),
        (lambda: s.fmu.fmi3EnterEventMode(s.fmu.component), "hasEventMode=false"),
        (lambda: s.fmu.doStep(currentCommunicationPoint=1.0, communicationStepSize=1e-4), "fmi3DoStep"),
    ]
    for call, text in cases:
        n = len(s.messages)
        with pytest.raises(FMICallException):
            call()
        assert len(s.messages) == n + 1 and s.messages[-1][0] == 3, s.messages[n:]  # fmi3Error
        assert text in s.messages[-1][2] and "fmi2" not in s.messages[-1][2], s.messages[-1]
    assert s.get("x") == x0
    s.step(1e-4)  # still usable
    s.free()


FAST_SCENARIOS = ["activation_direct", "detection_table_5_3"]  # about 1 s each


@pytest.mark.parametrize("scenario", FAST_SCENARIOS)
def test_shipped_scenarios_bitwise_as_fmi2(fmu3_paths, fmu_paths, scenario):
    """The four lock FMUs of a shipped scenario (start values of cosim.fmu_system.lock_system)
    in one Jacobi master over the scenario's stop time: FMI 3.0 and FMI 2.0 builds give
    identical states and events (inputs held, as FMI 3.0 has no input derivatives). The
    other shipped scenarios: the slow twin below."""
    r = _compare_scenario(fmu3_paths, fmu_paths, scenario)
    assert r["detector.alarm"].max() == 1  # the runs reach the alarm (and, direct, the activation)
    assert scenario != "activation_direct" or r["circuit.t_act"][-1] > 0


@pytest.mark.slow
@pytest.mark.parametrize(
    "scenario", sorted(p.stem for p in DATA.glob("*.toml") if p.stem not in FAST_SCENARIOS)
)
def test_shipped_scenarios_bitwise_as_fmi2_whole_run(fmu3_paths, fmu_paths, scenario):
    _compare_scenario(fmu3_paths, fmu_paths, scenario)


def _compare_scenario(fmu3_paths, fmu_paths, scenario):
    from cosim.fmu_system import lock_system
    from cosim.scenario import load_scenario

    sc = load_scenario(DATA / f"{scenario}.toml")
    params = lock_system(sc).params
    stop = sc["run"]["stop_time"]
    H = 1e-4  # the shipped scenarios' output interval
    rec = sorted({f"{a}.{b}" for (a, b), _ in LOCK_CONNECTIONS} | {"coil.x", "coil.v", "circuit.t_act"})
    t2, r2 = cosimulate(fmu_paths, params, stop, H, rec, derivatives=False)
    t3, r3 = cosimulate(fmu3_paths, params, stop, H, rec, derivatives=False, slave=Slave3)
    assert np.array_equal(t2, t3)
    for k in rec:
        assert np.array_equal(np.asarray(r2[k], float), np.asarray(r3[k], float)), k
    return r3


def test_cli_builds_fmi3_and_refuses_other_versions(cli, tmp_path):
    code, out, _ = cli("fmus", "build", "--fmi", "3", "--out", tmp_path, "--only", "circuit")
    assert code == 0 and "circuit" in out
    assert read_model_description(str(tmp_path / "circuit.fmu")).fmiVersion == "3.0"
    code, out, _ = cli("fmus", "build", "--fmi", "3", "--out", tmp_path, "--only", "circuit")
    assert code == 0 and "up to date" in out
    code, _, err = cli("fmus", "build", "--fmi", "2.5", "--out", tmp_path)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "--fmi" in err and "2, 3" in err


def test_cached_fmi3_builds_do_not_share_the_fmi2_folder(monkeypatch, tmp_path):
    import fmus.build as b

    seen = []
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setattr(b, "build_all", lambda out, cc=None, fmi_version=2: seen.append((out, fmi_version)))
    b.cached_fmus()
    b.cached_fmus(fmi_version=3)
    (d2, v2), (d3, v3) = seen
    assert (v2, v3) == (2, 3) and d3 != d2 and d3.name == d2.name + "-fmi3"
    with pytest.raises(ValueError, match="fmi_version"):
        build_fmu("coil", tmp_path, fmi_version=4)


@pytest.mark.skipif(compiler() is None, reason="needs a C compiler")
def test_sources_alone_build_a_working_fmi3_fmu(fmu3_paths, fmu_paths, tmp_path):
    """The sources/ of an FMI 3.0 FMU compile with a plain compiler (no flags beyond
    -shared -fPIC), and the FMU with that binary runs as the built one."""
    fmu = fmu3_paths["circuit"]
    stage = tmp_path / "fmu"
    with zipfile.ZipFile(fmu) as zf:
        zf.extractall(stage)
    lib = next((stage / "binaries").rglob("circuit.*"))
    lib.unlink()
    c_files = sorted(str(p) for p in (stage / "sources").glob("*.c"))
    res = subprocess.run(
        [compiler(), "-shared", "-fPIC", "-O2", "-ffp-contract=off", "-o", str(lib), *c_files, "-lm"],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    rebuilt = tmp_path / "circuit.fmu"
    shutil.make_archive(str(rebuilt.with_suffix("")), "zip", stage)
    rebuilt.with_suffix(".zip").rename(rebuilt)
    inputs, outs = ALONE["circuit"]
    _, a = run(rebuilt, 0.01, 1e-4, outs, inputs=inputs, slave=Slave3)
    _, b = run(fmu_paths["circuit"], 0.01, 1e-4, outs, inputs=inputs)
    for o in outs:
        assert np.array_equal(a[o], b[o]), o


@pytest.mark.skipif(compiler() is None, reason="needs a C compiler with sanitizers")
@pytest.mark.parametrize("name", ALL_MODELS)
def test_fmi3_layer_fuzzed_under_asan_ubsan(tmp_path_factory, name):
    """Random FMI 3.0 call sequences (fmus/fuzz/fuzz3.c: every function, arrays longer than
    the layer's buffers, invalid references, corrupted states) in an ASan/UBSan build:
    no finding, no leak, valid statuses, and the sequences reach stepping."""
    from fmus.build import build_fuzzer

    exe = build_fuzzer(name, tmp_path_factory.getbasetemp() / "fuzz3", sanitize=True, driver="fuzz3")
    res = subprocess.run(
        [str(exe), "20261215", "4000"],
        capture_output=True,
        text=True,
        timeout=300,
        env={"ASAN_OPTIONS": "detect_leaks=1", "UBSAN_OPTIONS": "print_stacktrace=1"},
    )
    assert res.returncode == 0, res.stdout + res.stderr[-4000:]
    steps = int(res.stdout.split(",")[-1].split()[0])
    # the coil's two String parameters (table_file, eddy_curve_file) are each set to a
    # missing file half the time, so fewer of its sequences initialise (192 measured)
    assert steps > 150, res.stdout


ARM_CASES = sorted(p.stem for p in (DATA.parent / "arm").glob("*.toml"))


@pytest.mark.parametrize("case", ARM_CASES)
def test_arm_cases_bitwise_as_fmi2(fmu3_paths, fmu2_all, case):
    """The two arm FMUs of every shipped arm case (cosim.arm_system.system_from_case) in
    the test master's Jacobi loop, 0.1 s at H = 1 ms with held inputs: FMI 3.0 and FMI 2.0
    builds give identical joint angles, rates, accelerations, path and torques."""
    from arm_master import cosimulate_arm

    from cosim.arm_case import load_case
    from cosim.arm_system import system_from_case

    system = system_from_case(load_case(DATA.parent / "arm" / f"{case}.toml"))
    t2, r2 = cosimulate_arm(fmu2_all, system, 1e-3, stop=0.1)
    t3, r3 = cosimulate_arm(fmu3_paths, system, 1e-3, stop=0.1, slave=Slave3)
    assert np.array_equal(t2, t3)
    for k in r2:
        assert np.array_equal(r2[k], r3[k]), k
    assert np.ptp(r3["q"]) > 0 and np.ptp(r3["u"]) > 0  # the arm moves under torque


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("cmake") is None, reason="needs cmake")
def test_cmake_route_builds_the_fmi3_fmu(tmp_path, fmu_paths):
    """Without a C compiler of ours (cc=""), fmpy.build (CMake, from sources/ and
    buildDescription.xml) builds the FMI 3.0 binary; it runs like the FMI 2.0 build."""
    p = build_fmu("circuit", tmp_path, cc="", fmi_version=3)
    assert validate_fmu(str(p)) == []
    a = simulate_fmu(str(p), stop_time=1e-3, step_size=1e-4, start_values={"V_sup": 11.0})
    b = simulate_fmu(str(fmu_paths["circuit"]), stop_time=1e-3, step_size=1e-4, start_values={"V_sup": 11.0})
    assert a["V_th"][-1] == 11.0 and np.array_equal(a["V_th"], b["V_th"])


def test_fmpy_dump_reads_the_fmi3_fmu(fmu3_paths, capsys):
    """fmpy.dump (what `fmpy info` prints) reads the FMI 3.0 description."""
    from fmpy import dump

    dump(str(fmu3_paths["detector"]))
    out = capsys.readouterr().out
    assert "FMI Version        3.0" in out and "Co-Simulation" in out and "alarm" in out
