"""What tools other than ours check (the FMI Compliance Checker, fmusim, libcosim, FMPy's
validator): DefaultExperiment with default start values, the declared direct
feedthrough, fmi2SetFMUstate in every state, fmi2Discard for status kinds the FMU cannot
provide, inclusive XML minima, units, generation date, version, author and license.

The call sequences of items 2-4 run through FMPy's raw calls and, unchanged, through the
sanitized C driver (fmus/fuzz/script.c, ASan/UBSan); both must print the same lines.
"""

import calendar
import re
import time
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmi_script import output_names, run_fmpy, run_sanitized
from fmpy import simulate_fmu
from fmu_master import _unzipped

from fmus.build import MODELS, build_fuzzer, compiler
from fmus.spec import load_spec

H = 1e-4
needs_cc = pytest.mark.skipif(compiler() is None, reason="needs a C compiler with sanitizers")


@pytest.fixture(scope="module")
def scripts(tmp_path_factory):
    """The sanitized script driver of every model, built on first use."""
    out, built = tmp_path_factory.mktemp("script"), {}

    def get(name):
        if name not in built:
            built[name] = build_fuzzer(name, out, sanitize=True, driver="script")
        return built[name]

    return get


def _both(fmu_paths, scripts, name, commands):
    """FMPy's result lines; under a C compiler also the sanitized driver's, which must agree."""
    got = run_fmpy(fmu_paths[name], commands)
    if compiler() is not None:
        _, unzip = _unzipped(fmu_paths[name])
        assert run_sanitized(scripts(name), commands, (Path(unzip) / "resources").as_uri()) == got
    return got


def _vr(md, name):
    return next(v for v in md.modelVariables if v.name == name)


def _set(md, k, name, value):
    v = _vr(md, name)
    cmd = {"Real": "setr", "Integer": "seti", "Boolean": "setb"}[v.type]
    return f"{cmd} {k} {v.valueReference} {float(value)!r}"


# ------------------------------------------------------------------ defect 1: DefaultExperiment


@pytest.mark.parametrize("name", MODELS)
def test_default_experiment_runs_with_default_start_values(fmu_paths, name):
    md, _ = _unzipped(fmu_paths[name])
    de = md.defaultExperiment
    res = simulate_fmu(str(fmu_paths[name]))  # start values, stop time and step of the FMU itself
    assert res["time"][-1] == pytest.approx(float(de.stopTime), rel=1e-12)
    for col in res.dtype.names:
        assert np.all(np.isfinite(res[col].astype(float))), col


# ------------------------------------------------------------------ defect 2: direct feedthrough

# Operating points (parameters, inputs, steps of H) and, per context, the base inputs set
# after restoring the point and the perturbed values of each input. The coil's contexts
# reach every branch of its input events: flight with eddy cells, the join of the
# supplementary inductor (L_th from 0 to > 0, with and without i_join), and contact near
# release (f_m about 98.7 N at stand-by, 94.9 N after a join of 0.5 H with i_join = 0), and a
# charged series capacitor.
EDDY = {"n_e": 2, "R_e[1]": 2e7, "R_e[2]": 5e7, "G_e[1]": 3e3, "G_e[2]": 1e4}
PERTURB = {
    "coil": {
        "F_ex": [0.0, 1000.0],
        "V_th": [10.0, 40.0],
        "R_th": [300.0],
        "L_th": [0.5],
        "S_th": [2e4],
        "i_join": [0.05, -0.05],
        "V_s": [0.0, 50.0],
    },
    "circuit": {"i": [0.3], "q": [0.02], "psi": [0.5], "alarm": [1.0], "t_alarm": [0.001]},
    "detector": {"V_sens": [2.5]},
    "load": {"x_a": [1e-4], "v_a": [0.01]},
}
CONTEXTS = {
    "coil": [
        (EDDY, {"F_ex": 120.0, "V_th": 12.0, "R_th": 500.0}, 50, {}),
        (EDDY, {"F_ex": 120.0, "V_th": 12.0, "R_th": 500.0}, 50, {"L_th": 0.5}),
        ({}, {}, 5, {}),
        ({}, {}, 5, {"F_ex": 96.0}),
        ({}, {}, 5, {"F_ex": 96.0, "L_th": 0.5}),
        ({}, {"S_th": 1e4}, 20, {}),
        # the drive opened behind 2 kohm: the 30 V clamp conducts (V_sens, i_s, clamp)
        ({}, {"V_th": 12.0, "R_th": 500.0}, 5, {"V_th": 0.0, "R_th": 2000.0, "V_s": 30.0}),
    ],
    "circuit": [
        ({"activation": a, "t_switch": 0.0}, {"alarm": True, "i": 0.1, "q": 1e-3}, 20, {})
        for a in (0, 1, 2, 3)
    ]
    # the power-limited converter without output capacitor folds back with i (V_th, v_up)
    + [({"activation": 1, "t_switch": 0.0, "P_in_max": 10.0}, {"alarm": True, "i": 0.1, "q": 1e-3}, 20, {})],
    "detector": [({"noise_sigma": 0.01, "n_learn": 10}, {"V_sens": 2.8}, 30, {})],
    "load": [
        ({"kind": 3, "t_start": 0.001}, {}, 30, {}),
        # the armature mount: F_ex is the washer's force on the armature (x_a, v_a)
        ({"kind": 3, "t_start": 0.001, "mount_k": 1e6, "mount_c": 100.0, "mount_m": 13.3}, {}, 30, {}),
    ],
}


def _feedthrough_script(md, name):
    """Commands and, per command index of an ``outs`` line, (context, input or None)."""
    cmds, tags = [], {}
    for c, (params, inputs, steps, base) in enumerate(CONTEXTS[name]):
        cmds += ["new 0", "setup 0"] + [_set(md, 0, k, v) for k, v in params.items()] + ["enter 0"]
        cmds += [_set(md, 0, k, v) for k, v in inputs.items()] + ["exit 0"]
        cmds += [f"step 0 {n * H!r} {H!r}" for n in range(steps)] + ["save 0 0"]
        for u, values in [(None, [None])] + list(PERTURB[name].items()):
            for x in values:
                point = dict(base)
                if u is not None:
                    point[u] = x
                cmds += ["load 0 0"] + [_set(md, 0, k, v) for k, v in point.items()] + ["outs 0"]
                tags[len(cmds) - 1] = (c, u)
        cmds += ["freestate 0 0", "free 0"]
    return cmds, tags


@pytest.mark.parametrize("name", MODELS)
def test_declared_direct_feedthrough_is_exactly_what_changes(fmu_paths, scripts, name):
    md, _ = _unzipped(fmu_paths[name])
    cmds, tags = _feedthrough_script(md, name)
    lines = _both(fmu_paths, scripts, name, cmds)
    assert all(line.split()[0] == "0" for line in lines), [(c, r) for c, r in zip(cmds, lines) if r[0] != "0"]
    outs = output_names(md)
    base, changed = {}, {u: set() for u in PERTURB[name]}
    for i, (c, u) in tags.items():
        vals = lines[i].split()[1:]
        if u is None:
            base[c] = vals
        else:
            changed[u] |= {n for n, a, b in zip(outs, base[c], vals) if a != b}
    declared = {u: set() for u in PERTURB[name]}
    for unknown in md.outputs:
        for d in unknown.dependencies:
            declared[d.name].add(unknown.variable.name)
    assert changed == declared, [(u, sorted(changed[u]), sorted(declared[u])) for u in changed]


# ------------------------------------------------------------------ defect 3: fmi2SetFMUstate


@pytest.mark.parametrize("name", MODELS)
def test_state_from_step_complete_restores_in_instantiated_and_initialization_mode(fmu_paths, scripts, name):
    md, _ = _unzipped(fmu_paths[name])
    init = ["setup {k}", "enter {k}", "exit {k}"]
    cmds = ["new 0"] + [c.format(k=0) for c in init] + [f"step 0 {n * H!r} {H!r}" for n in range(20)]
    cmds += ["save 0 0", "serial 0 0"]  # stepComplete at t = 20 H, through serialization as fmusim does
    cmds += [f"step 0 {(20 + n) * H!r} {H!r}" for n in range(10)] + ["outs 0"]
    cmds += ["new 1", "load 1 0"] + [f"step 1 {(20 + n) * H!r} {H!r}" for n in range(10)] + ["outs 1"]
    cmds += ["new 2", "setup 2", "enter 2", "load 2 0"] + [
        f"step 2 {(20 + n) * H!r} {H!r}" for n in range(10)
    ]
    cmds += [
        "outs 2",
        "new 3",
        "save 3 1",
        "load 0 1",
        "exit 0",
        "setup 0",
        "enter 0",
        "exit 0",
        f"step 0 0.0 {H!r}",
    ]  # and back: instance 0 takes the state of a fresh instance
    lines = _both(fmu_paths, scripts, name, cmds)
    head = len(cmds) - 5  # up to "load 0 1": every call OK
    assert {r.split()[0] for r in lines[:head]} == {"0"}, list(zip(cmds, lines))
    assert lines[cmds.index("outs 1")] == lines[cmds.index("outs 0")] == lines[cmds.index("outs 2")]
    # instance 0 is instantiated again: exitInitializationMode is refused, the full start works
    assert lines[-5:] == ["3", "0", "0", "0", "0"]


# ------------------------------------------------------------------ defect 4: fmi2GetStatus


@pytest.mark.parametrize("name", MODELS)
def test_status_kinds_not_provided_are_discard(fmu_paths, scripts, name):
    cmds = [
        "new 0",
        "setup 0",
        "enter 0",
        "exit 0",
        f"step 0 0.0 {H!r}",
        "status 0",
        "terminate 0",
        "status 0",
    ]
    lines = _both(fmu_paths, scripts, name, cmds)
    # DoStepStatus 2 (discard), LastSuccessfulTime 0, Real DoStep 2, Integer 2, Terminated 0,
    # Boolean DoStep 2, String Pending 2
    assert lines[5] == lines[7] == "0 2 0 2 2 0 2 2"


# ------------------------------------------------------------------ defect 5: inclusive minima


def _xml(path):
    with zipfile.ZipFile(path) as zf:
        return ET.fromstring(zf.read("modelDescription.xml"))


@pytest.mark.parametrize("name", MODELS)
def test_every_xml_minimum_and_maximum_is_accepted(fmu_paths, scripts, name):
    # FMI 2.0 min/max are inclusive: the FMU must accept a parameter or input set to either
    md, _ = _unzipped(fmu_paths[name])
    cmds, n = ["new 0"], 0
    for v in md.modelVariables:
        if v.causality in ("parameter", "input") and v.type in ("Real", "Integer"):
            for bound in (v.min, v.max):
                if bound is not None:
                    cmds += [_set(md, 0, v.name, bound), "reset 0"]
                    n += 1
    lines = _both(fmu_paths, scripts, name, cmds)
    refused = [c for c, r in zip(cmds, lines) if r != "0"]
    assert n > 0 and refused == []


@pytest.mark.parametrize("name", MODELS)
def test_open_bounds_have_no_xml_bound_and_are_refused(fmu_paths, name):
    spec = load_spec(name)
    xml = {sv.get("name"): sv for sv in _xml(fmu_paths[name]).iter("ScalarVariable")}
    opened = [v for v in spec.variables if v.min_open or v.max_open]
    assert opened
    md, _ = _unzipped(fmu_paths[name])
    cmds = ["new 0"]
    for v in opened:
        typ = xml[v.name].find("Real")
        assert ("min" not in typ.attrib) if v.min_open else True, v.name
        assert ("max" not in typ.attrib) if v.max_open else True, v.name
        assert "[> " in xml[v.name].get("description") or "[< " in xml[v.name].get("description")
        cmds.append(_set(md, 0, v.name, v.min if v.min_open else v.max))
    assert set(run_fmpy(fmu_paths[name], cmds)[1:]) == {"3"}


# ------------------------------------------------------------------ defects 6 and 8: units, metadata


def test_load_stiffness_unit_has_no_base_unit_of_n_per_m(fmu_paths):
    # k_b of F = k_b delta^n is kg m^(1-n) s^-2: no integer base exponents for n = 1.5
    units = {u.get("name"): u for u in _xml(fmu_paths["load"]).iter("Unit")}
    assert units["N/m^n"].find("BaseUnit") is None
    assert units["N"].find("BaseUnit").attrib == {"kg": "1", "m": "1", "s": "-2"}  # the others keep theirs


@pytest.mark.parametrize("name", MODELS)
def test_model_description_has_build_date_version_author_license(fmu_paths, name):
    from importlib.metadata import version

    root = _xml(fmu_paths[name])
    stamp = root.get("generationDateAndTime")
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", stamp)
    built = calendar.timegm(time.strptime(stamp, "%Y-%m-%dT%H:%M:%SZ"))
    assert abs(built - fmu_paths[name].stat().st_mtime) < 120  # the time of this build, not a fixed date
    assert root.get("version") == version("selfsense")
    assert root.get("author") and root.get("license") == "MIT" and root.get("copyright")


def test_source_date_epoch_fixes_the_generation_date(monkeypatch):
    from fmus.generate import model_description

    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    assert 'generationDateAndTime="2023-11-14T22:13:20Z"' in model_description(load_spec("circuit"))


def test_state_with_a_load_table_restores_into_a_fresh_instance(fmu_paths):
    # the table (fixed data built from the parameters) is not in the FMU state: the
    # instance rebuilds it from the restored parameters; other strings are refused
    from fmu_master import FMICallException, Slave

    table = "time,F_ex\n0,0\n0.01,100\n"
    a = Slave(fmu_paths["load"], params=dict(kind=2, table=table))
    for _ in range(20):
        a.step(H)
    state = a.fmu.getFMUstate()
    a.step(H)
    want = a.get("F_ex")
    b = Slave(fmu_paths["load"], name="b", params=dict(table=table), initialize=False)  # initializationMode
    b.fmu.setFMUstate(state)
    b.t = 20 * H
    b.step(H)
    assert b.get("F_ex") == want == [pytest.approx(100.0 * 21 * H / 0.01, rel=1e-12)]
    other = Slave(fmu_paths["load"], name="c", params=dict(table="0,0;1,5"), initialize=False)
    with pytest.raises(FMICallException):
        other.fmu.setFMUstate(state)
    assert any("other String parameter values" in m for _, _, m in other.messages)
    a.fmu.freeFMUstate(state)
    for s in (a, b, other):
        s.fmu.freeInstance()
