"""The FMUs as any FMI 2.0 master sees them: validation, fmpy.simulate_fmu, independent
instances, exact state rollback, and fmi2Error with a logged message for every misuse."""

import math

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu
from fmu_master import FMICallException, Slave, _unzipped

MODELS = ["coil", "circuit", "detector", "load"]
# inputs that exercise each model (constant in time)
INPUTS = {
    "coil": dict(F_ex=120.0, V_th=12.0, R_th=500.0),
    "circuit": dict(i=0.1, q=1e-3, alarm=True),
    "detector": dict(V_sens=2.8),
    "load": {},
}
PARAMS = {
    "coil": dict(n_e=2),
    "circuit": {},
    "detector": dict(noise_sigma=0.01, n_learn=10),
    "load": dict(kind=3, t_start=0.001),
}


@pytest.mark.parametrize("name", MODELS)
def test_validate_fmu_reports_no_problem(fmu_paths, name):
    assert validate_fmu(str(fmu_paths[name])) == []


@pytest.mark.parametrize("name", MODELS)
def test_simulate_fmu_runs_alone_with_inputs(fmu_paths, name):
    md, _ = _unzipped(fmu_paths[name])
    ins = [v for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
    sig = None
    if ins:
        dt = np.dtype([("time", np.float64)] + [(v.name, np.float64) for v in ins])
        sig = np.zeros(3, dtype=dt)
        sig["time"] = [0.0, 0.01, 0.02]
        for v in ins:
            sig[v.name] = INPUTS[name].get(v.name, float(v.start))
    res = simulate_fmu(
        str(fmu_paths[name]), stop_time=0.02, output_interval=1e-3, input=sig, start_values=PARAMS[name]
    )
    assert len(res) == 21
    for col in res.dtype.names:
        assert np.all(np.isfinite(res[col].astype(float))), col
    if name == "coil":
        assert res["x"][-1] > 0  # 120 N pulls the armature off


def _trace(s, n, h, names):
    out = []
    for _ in range(n):
        s.step(h)
        out.append(s.get(*names))
    return np.array(out, dtype=float)


@pytest.mark.parametrize("name", MODELS)
def test_two_instances_are_independent(fmu_paths, name):
    md, _ = _unzipped(fmu_paths[name])
    outs = [v.name for v in md.modelVariables if v.causality == "output"]
    solo = Slave(fmu_paths[name], params=PARAMS[name], inputs=INPUTS[name])
    ref = _trace(solo, 60, 1e-4, outs)
    solo.free()
    a = Slave(fmu_paths[name], name="a", params=PARAMS[name], inputs=INPUTS[name])
    b = Slave(
        fmu_paths[name],
        name="b",
        inputs={k: 0.5 * v for k, v in INPUTS[name].items() if not isinstance(v, bool)},
    )
    got = []
    for _ in range(60):  # interleaved calls
        b.step(1e-4)
        a.step(1e-4)
        b.get(*outs)
        got.append(a.get(*outs))
    assert np.array_equal(np.array(got, dtype=float), ref)
    a.free()
    b.free()


@pytest.mark.parametrize("name", MODELS)
def test_fmu_state_restores_a_step_exactly(fmu_paths, name):
    md, _ = _unzipped(fmu_paths[name])
    outs = [v.name for v in md.modelVariables if v.causality == "output"]
    s = Slave(fmu_paths[name], params=PARAMS[name], inputs=INPUTS[name])
    _trace(s, 30, 1e-4, outs)
    state = s.fmu.getFMUstate()
    t0 = s.t
    first = _trace(s, 40, 1e-4, outs)
    s.fmu.setFMUstate(state)
    s.t = t0
    assert np.array_equal(_trace(s, 40, 1e-4, outs), first)
    # serialized and restored: the same again
    blob = s.fmu.serializeFMUstate(state)
    s.fmu.freeFMUstate(state)
    state2 = s.fmu.deSerializeFMUstate(blob)
    s.fmu.setFMUstate(state2)
    s.t = t0
    assert np.array_equal(_trace(s, 40, 1e-4, outs), first)
    s.fmu.freeFMUstate(state2)
    s.free()


def _raw(path, name="raw"):
    md, unzip = _unzipped(path)
    s = Slave.__new__(Slave)
    s.md, s.vars, s.messages = md, {v.name: v for v in md.modelVariables}, []
    from fmu_master import (
        _libc,
        fmi2CallbackAllocateMemoryTYPE,
        fmi2CallbackFreeMemoryTYPE,
        fmi2CallbackFunctions,
        fmi2CallbackLoggerTYPE,
    )

    s._cb = fmi2CallbackFunctions()
    s._cb.logger = fmi2CallbackLoggerTYPE(
        lambda e, i, st, c, m: s.messages.append((st, c.decode(), m.decode()))
    )
    s._cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(lambda n, z: _libc.calloc(n, z))
    s._cb.freeMemory = fmi2CallbackFreeMemoryTYPE(lambda p: _libc.free(p))
    s.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=name_of(md), instanceName=name)
    s.fmu.instantiate(callbacks=s._cb)
    s.t = 0.0
    return s


def name_of(md):
    return md.coSimulation.modelIdentifier


def expect_error(s, fn, *args, text):
    n = len(s.messages)
    with pytest.raises(FMICallException) as exc:
        fn(*args)
    assert exc.value.status == 3  # fmi2Error, not fmi2Fatal
    logged = [m for st, _, m in s.messages[n:] if st == 3]
    assert logged and any(text in m for m in logged), (text, logged)


@pytest.mark.parametrize("name", MODELS)
def test_calls_out_of_order_are_errors(fmu_paths, name):
    s = _raw(fmu_paths[name])
    vr0 = [0]
    expect_error(s, s.fmu.doStep, 0.0, 1e-3, text="not allowed in state instantiated")
    expect_error(s, s.fmu.exitInitializationMode, text="not allowed")
    expect_error(s, s.fmu.getReal, vr0, text="not allowed")
    expect_error(s, s.fmu.terminate, text="not allowed")
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    expect_error(s, s.fmu.setupExperiment, None, 0.0, None, text="not allowed")
    expect_error(s, s.fmu.doStep, 0.0, 1e-3, text="not allowed")
    s.fmu.exitInitializationMode()
    expect_error(s, s.fmu.enterInitializationMode, text="not allowed")
    s.fmu.doStep(0.0, 1e-3)
    expect_error(s, s.fmu.doStep, 0.5, 1e-3, text="does not match")
    expect_error(s, s.fmu.doStep, 1e-3, -1e-3, text="step size > 0")
    expect_error(s, s.fmu.doStep, 1e-3, math.nan, text="step size > 0")
    s.fmu.doStep(1e-3, 1e-3)  # still usable: the rejected calls had no effect
    s.fmu.terminate()
    expect_error(s, s.fmu.doStep, 2e-3, 1e-3, text="not allowed in state terminated")
    s.fmu.reset()  # back to instantiated, reusable
    s.fmu.enterInitializationMode()
    s.fmu.exitInitializationMode()
    s.fmu.doStep(0.0, 1e-3)
    s.fmu.freeInstance()


@pytest.mark.parametrize("name", MODELS)
def test_invalid_value_references_and_nan_inputs(fmu_paths, name):
    s = Slave(fmu_paths[name], params=PARAMS[name], inputs=INPUTS[name])
    expect_error(s, s.fmu.getReal, [100000], text="invalid value reference")
    expect_error(s, s.fmu.getInteger, [100000], text="invalid value reference")
    expect_error(s, s.fmu.setBoolean, [100000], [True], text="invalid value reference")
    expect_error(s, s.fmu.getString, [100000], text="invalid value reference")
    for v in s.md.modelVariables:
        if v.causality == "input" and v.type == "Real":
            expect_error(s, s.fmu.setReal, [v.valueReference], [math.nan], text="not finite")
            expect_error(s, s.fmu.setReal, [v.valueReference], [math.inf], text="not finite")
        if v.causality == "output":
            fn = {"Real": s.fmu.setReal, "Integer": s.fmu.setInteger, "Boolean": s.fmu.setBoolean}[v.type]
            expect_error(s, fn, [v.valueReference], [0], text="is an output")
        if v.causality == "parameter" and v.type == "Real":
            expect_error(s, s.fmu.setReal, [v.valueReference], [1.0], text="fixed parameter")
    s.step(1e-4)
    outs = [v.valueReference for v in s.md.modelVariables if v.causality == "output" and v.type == "Real"]
    assert all(math.isfinite(x) for x in s.fmu.getReal(outs))
    s.free()


INVALID = [
    ("coil", "R_c", 0.0),
    ("coil", "R_c", -1.0),
    ("coil", "N", 0.0),
    ("coil", "N", -5.0),
    ("coil", "A_eq", 0.0),
    ("coil", "m", 0.0),
    ("coil", "l", -1e-5),
    ("coil", "n_e", 9),
    ("coil", "R_e[1]", 0.0),
    ("coil", "G_e[3]", -1.0),
    ("coil", "junction", 2),
    ("coil", "rtol", 0.0),
    ("circuit", "Z_x", -1.0),
    ("circuit", "C", 0.0),
    ("circuit", "L_s", 0.0),
    ("circuit", "i_safe", 0.0),
    ("circuit", "t_switch", -1e-3),
    ("circuit", "activation", 4),
    ("detector", "T_s", 0.0),
    ("detector", "T_s", -1e-3),
    ("detector", "M", 0),
    ("detector", "h", 0.0),
    ("detector", "sigma", 0.0),
    ("detector", "noise_sigma", -1.0),
    ("detector", "n_learn", 0),
    ("detector", "method", 3),
    ("detector", "method", -1),
    ("load", "duration", 0.0),
    ("load", "ram_mass", 0.0),
    ("load", "kind", 4),
    ("load", "transfer", 2.0),
    ("load", "buffer_n", 0.5),
    ("circuit", "V_sup", 0.0),
    ("load", "pullback", 0.0),
    ("detector", "M", 8193),
    ("detector", "n_learn", 8193),
]


@pytest.mark.parametrize("name, key, value", INVALID)
def test_invalid_parameters_are_errors(fmu_paths, name, key, value):
    s = _raw(fmu_paths[name])
    v = s.vars[key]
    fn = s.fmu.setReal if v.type == "Real" else s.fmu.setInteger
    expect_error(s, fn, [v.valueReference], [value], text=key)
    # the value was not taken: initialization still succeeds with the start value
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.fmu.exitInitializationMode()
    s.fmu.freeInstance()


def test_cross_parameter_checks_at_initialization(fmu_paths):
    s = _raw(fmu_paths["detector"])
    s.fmu.setInteger([s.vars["method"].valueReference], [1])  # glr, learning sigma
    s.fmu.setBoolean([s.vars["learn_sigma"].valueReference], [True])
    s.fmu.setInteger([s.vars["n_learn"].valueReference], [1])
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    expect_error(s, s.fmu.exitInitializationMode, text="n_learn >= 2")
    s.fmu.freeInstance()


def test_stop_time_and_guid(fmu_paths):
    s = Slave(fmu_paths["load"], stop=1e-3)
    expect_error(s, s.fmu.doStep, 0.0, 2e-3, text="past the stop time")
    s.fmu.freeInstance()
    md, unzip = _unzipped(fmu_paths["load"])
    bad = FMU2Slave(guid="{not-the-guid}", unzipDirectory=unzip, modelIdentifier="load", instanceName="x")
    with pytest.raises(Exception, match="instantiate"):
        bad.instantiate()


def test_initial_unknowns_in_initialization_mode(fmu_paths):
    # a master propagating the initial drive (circuit -> coil) reads outputs in
    # initializationMode: they are computed from the current parameters and inputs
    c = _raw(fmu_paths["circuit"])
    c.fmu.setupExperiment(startTime=0.0)
    c.fmu.enterInitializationMode()
    vr = c.vars["V_th"].valueReference
    assert c.fmu.getReal([vr]) == [12.2]
    c.fmu.setReal([c.vars["V_sup"].valueReference], [11.0])
    assert c.fmu.getReal([vr]) == [11.0]
    c.fmu.exitInitializationMode()
    c.fmu.freeInstance()
    k = _raw(fmu_paths["coil"])
    k.fmu.setupExperiment(startTime=0.0)
    k.fmu.enterInitializationMode()
    k.fmu.setReal([k.vars["V_th"].valueReference, k.vars["R_th"].valueReference], [11.0, 500.0])
    assert k.fmu.getReal([k.vars["i"].valueReference])[0] == pytest.approx(11.0 / 554.5, rel=1e-15)
    k.fmu.exitInitializationMode()
    k.fmu.freeInstance()
