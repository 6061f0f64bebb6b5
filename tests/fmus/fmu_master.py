"""A minimal FMI 2.0 co-simulation master on fmpy's raw FMU2Slave (no fmpy helpers),
used by the FMU tests to drive one FMU alone with given inputs."""

from __future__ import annotations

import ctypes

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

__all__ = ["Slave", "FMICallException", "run"]

_EXTRACTED: dict = {}
_libc = ctypes.CDLL(None)
_libc.calloc.restype = ctypes.c_void_p
_libc.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
_libc.free.argtypes = [ctypes.c_void_p]


def _unzipped(path):
    path = str(path)
    if path not in _EXTRACTED:
        _EXTRACTED[path] = (read_model_description(path), extract(path))
    return _EXTRACTED[path]


class Slave:
    """One FMU instance: instantiate, set parameters, initialize, step, get.

    Every message the FMU logs is kept in ``messages`` as (status, category, text).
    """

    def __init__(
        self,
        path,
        name="inst",
        params=None,
        inputs=None,
        start=0.0,
        stop=None,
        logging=False,
        initialize=True,
    ):
        md, unzip = _unzipped(path)
        self.md = md
        self.vars = {v.name: v for v in md.modelVariables}
        self.messages = []

        def log(env, inst, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self._cb = fmi2CallbackFunctions()
        self._cb.logger = fmi2CallbackLoggerTYPE(log)
        self._cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(lambda n, s: _libc.calloc(n, s))
        self._cb.freeMemory = fmi2CallbackFreeMemoryTYPE(lambda p: _libc.free(p))
        self.fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=unzip,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate(callbacks=self._cb, loggingOn=logging)
        self.fmu.setupExperiment(startTime=start, stopTime=stop)
        self.t = start
        if params:
            self.set(**params)
        self.fmu.enterInitializationMode()
        if inputs:
            self.set(**inputs)
        if initialize:
            self.fmu.exitInitializationMode()

    def _split(self, names):
        out = {}
        for n in names:
            v = self.vars[n]
            out.setdefault(v.type, []).append((n, v.valueReference))
        return out

    def set(self, **values):
        """Set variables by name (any type)."""
        for typ, items in self._split(values).items():
            vrs = [vr for _, vr in items]
            vals = [values[n] for n, _ in items]
            if typ == "Real":
                self.fmu.setReal(vrs, [float(x) for x in vals])
            elif typ == "Integer":
                self.fmu.setInteger(vrs, [int(x) for x in vals])
            elif typ == "Boolean":
                self.fmu.setBoolean(vrs, [bool(x) for x in vals])
            else:
                self.fmu.setString(vrs, [str(x) for x in vals])

    def get(self, *names):
        """Values of the named variables, in order."""
        res = {}
        for typ, items in self._split(names).items():
            vrs = [vr for _, vr in items]
            got = {
                "Real": self.fmu.getReal,
                "Integer": self.fmu.getInteger,
                "Boolean": self.fmu.getBoolean,
                "String": self.fmu.getString,
            }[typ](vrs)
            res.update({n: g for (n, _), g in zip(items, got)})
        return [res[n] for n in names]

    def step(self, h):
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.t += h

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def run(path, stop, h, outputs, params=None, inputs=None, start=0.0, slave=None):
    """Drive one FMU alone with fixed step ``h``.

    ``inputs`` maps an input name to a constant or a function of time (evaluated at each
    communication point). Returns ``(time, {output: array})`` including t = start.
    ``slave`` is the instance class (default :class:`Slave`; ``fmu_master3.Slave3`` for an
    FMI 3.0 build).
    """
    slave = slave or Slave
    inputs = inputs or {}

    def at(t):
        return {k: (f(t) if callable(f) else f) for k, f in inputs.items()}

    s = slave(path, params=params, inputs=at(start), start=start)
    n = int(round((stop - start) / h))
    time = start + h * np.arange(n + 1)
    rec = {k: np.empty(n + 1) for k in outputs}
    for j, t in enumerate(time):
        if j:
            s.step(h)
            if inputs:
                s.set(**at(t))
        for k, v in zip(outputs, s.get(*outputs)):
            rec[k][j] = v
    s.free()
    return time, rec


# connections of the EM lock: (from instance, output) -> (to instance, input)
LOCK_CONNECTIONS = [
    (("load", "F_ex"), ("coil", "F_ex")),
    (("circuit", "V_th"), ("coil", "V_th")),
    (("circuit", "R_th"), ("coil", "R_th")),
    (("circuit", "L_th"), ("coil", "L_th")),
    (("circuit", "S_th"), ("coil", "S_th")),
    (("circuit", "i_join"), ("coil", "i_join")),
    (("circuit", "V_s"), ("coil", "V_s")),
    (("coil", "i"), ("circuit", "i")),
    (("coil", "q_s"), ("circuit", "q")),
    (("coil", "psi"), ("circuit", "psi")),
    (("coil", "V_sens"), ("detector", "V_sens")),
    (("detector", "alarm"), ("circuit", "alarm")),
    (("detector", "t_alarm"), ("circuit", "t_alarm")),
]
ORDER = ["load", "circuit", "coil", "detector"]  # propagation order at a communication point


def cosimulate(paths, params, stop, h, record, derivatives=True, slave=None):
    """Fixed-step co-simulation of the four lock FMUs (Jacobi steps; at each communication
    point the outputs are propagated in ORDER, which follows the direct feedthrough, so
    every input holds the value of its source at that point; with ``derivatives`` the
    load's dF_ex/dt and d2F_ex/dt2 go to the coil's input derivatives).
    ``slave`` is the instance class (default :class:`Slave`; ``fmu_master3.Slave3`` for FMI
    3.0 builds, which have no input derivatives: use ``derivatives=False``).
    Returns (time, {"inst.var": array})."""
    slave = slave or Slave
    s = {}
    for name in ORDER:
        s[name] = slave(paths[name], name=name, params=params.get(name), initialize=False)

    def propagate(init=False):
        for name in ORDER:
            ins = {dst[1]: None for src, dst in LOCK_CONNECTIONS if dst[0] == name}
            if ins:
                vals = {}
                for src, dst in LOCK_CONNECTIONS:
                    if dst[0] == name:
                        vals[dst[1]] = s[src[0]].get(src[1])[0]
                s[name].set(**vals)
                # F_ex follows its Taylor polynomial over the step
                if derivatives and name == "coil" and not init:
                    vr_l, vr_c = s["load"].vars["F_ex"].valueReference, s["coil"].vars["F_ex"].valueReference
                    d = s["load"].fmu.getRealOutputDerivatives([vr_l, vr_l], [1, 2])
                    s["coil"].fmu.setRealInputDerivatives([vr_c, vr_c], [1, 2], d)

    propagate(init=True)  # the initial drive reaches the coil before its stand-by state is computed
    for name in ORDER:
        s[name].fmu.exitInitializationMode()
    n = int(round(stop / h))
    time = h * np.arange(n + 1)
    rec = {k: np.empty(n + 1) for k in record}
    for j in range(n + 1):
        if j:
            for name in ORDER:
                s[name].step(h)
        propagate()
        for k in record:
            inst, var = k.split(".")
            rec[k][j] = s[inst].get(var)[0]
    for x in s.values():
        x.free()
    return time, rec
