"""FMI call sequences run two ways: through FMPy's raw FMU2Slave calls on the built FMU, and
through the sanitized C driver ``fmus/fuzz/script.c`` (ASan/UBSan) linked with the same
sources. Both print one line a command, ``status [values]`` (see script.c for the
commands); a test compares the two and reads the FMPy run."""

from __future__ import annotations

import ctypes
import subprocess
from pathlib import Path

from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmu_master import _libc, _unzipped

__all__ = ["run_fmpy", "run_sanitized", "output_names"]

# fmi2StatusKind: fmi2DoStepStatus 0, fmi2PendingStatus 1, fmi2LastSuccessfulTime 2, fmi2Terminated 3
_DO_STEP, _PENDING, _LAST_TIME, _TERMINATED = 0, 1, 2, 3


def output_names(md) -> list[str]:
    """Output names in the order the driver prints them: Real, Integer, Boolean, by value reference."""
    outs = [v for v in md.modelVariables if v.causality == "output"]
    order = {"Real": 0, "Integer": 1, "Boolean": 2}
    return [v.name for v in sorted(outs, key=lambda v: (order[v.type], v.valueReference))]


def _status(fn, *args) -> int:
    try:
        fn(*args)
    except FMICallException as exc:
        return int(exc.status)
    return 0


class _Runner:
    def __init__(self, path):
        self.md, self.unzip = _unzipped(path)
        self.by_vr = {(v.type, v.valueReference): v for v in self.md.modelVariables}
        self.outs = [next(v for v in self.md.modelVariables if v.name == n) for n in output_names(self.md)]
        self.inst, self.states = {}, {}
        self._cb = fmi2CallbackFunctions()
        self._cb.logger = fmi2CallbackLoggerTYPE(lambda *a: None)
        self._cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(lambda n, s: _libc.calloc(n, s))
        self._cb.freeMemory = fmi2CallbackFreeMemoryTYPE(lambda p: _libc.free(p))

    def new(self, k):
        f = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.unzip,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName="script",
        )
        st = _status(f.instantiate, False, self._cb)
        self.inst[k] = f
        return f"{st}"

    def outputs(self, f):
        vals = []
        try:
            for v in self.outs:
                get = {"Real": f.getReal, "Integer": f.getInteger, "Boolean": f.getBoolean}[v.type]
                x = get([v.valueReference])[0]
                vals.append(f"{x:.17g}" if v.type == "Real" else str(int(x)))
        except FMICallException as exc:
            return f"{int(exc.status)}"
        return "0 " + " ".join(vals)

    def status(self, f):
        st, r, i, b, s = (
            ctypes.c_int(),
            ctypes.c_double(),
            ctypes.c_int(),
            ctypes.c_int(),
            ctypes.c_char_p(),
        )
        c = f.component
        codes = [
            _status(f.fmi2GetStatus, c, _DO_STEP, ctypes.byref(st)),
            _status(f.fmi2GetRealStatus, c, _LAST_TIME, ctypes.byref(r)),
            _status(f.fmi2GetRealStatus, c, _DO_STEP, ctypes.byref(r)),
            _status(f.fmi2GetIntegerStatus, c, _DO_STEP, ctypes.byref(i)),
            _status(f.fmi2GetBooleanStatus, c, _TERMINATED, ctypes.byref(b)),
            _status(f.fmi2GetBooleanStatus, c, _DO_STEP, ctypes.byref(b)),
            _status(f.fmi2GetStringStatus, c, _PENDING, ctypes.byref(s)),
        ]
        return "0 " + " ".join(map(str, codes))

    def serial(self, f, s):
        try:
            blob = f.serializeFMUState(self.states[s])
            copy = f.deserializeFMUState(blob)
            f.freeFMUState(self.states[s])
        except FMICallException as exc:
            return f"{int(exc.status)}"
        self.states[s] = copy
        return "0"

    def run(self, line):
        w = line.split()
        cmd, k = w[0], int(w[1])
        if cmd == "new":
            return self.new(k)
        f = self.inst[k]
        simple = {
            "setup": lambda: f.setupExperiment(startTime=0.0),
            "enter": f.enterInitializationMode,
            "exit": f.exitInitializationMode,
            "terminate": f.terminate,
            "reset": f.reset,
        }
        if cmd in simple:
            return f"{_status(simple[cmd])}"
        if cmd == "free":
            f.freeInstance()
            del self.inst[k]
            return "0"
        if cmd in ("setr", "seti", "setb"):
            vr, x = int(w[2]), float(w[3])
            fn = {"setr": (f.setReal, x), "seti": (f.setInteger, int(x)), "setb": (f.setBoolean, x != 0.0)}[
                cmd
            ]
            return f"{_status(fn[0], [vr], [fn[1]])}"
        if cmd == "step":
            return f"{_status(f.doStep, float(w[2]), float(w[3]), True)}"
        if cmd == "outs":
            return self.outputs(f)
        if cmd == "status":
            return self.status(f)
        s = int(w[2])
        if cmd == "save":
            try:
                self.states[s] = f.getFMUState()
            except FMICallException as exc:
                return f"{int(exc.status)}"
            return "0"
        if cmd == "load":
            return f"{_status(f.setFMUState, self.states[s])}"
        if cmd == "serial":
            return self.serial(f, s)
        if cmd == "freestate":
            st = _status(f.freeFMUState, self.states.pop(s))
            return f"{st}"
        raise ValueError(line)

    def close(self):
        f = next(iter(self.inst.values()), None)
        for st in self.states.values():
            if f is not None:
                f.freeFMUState(st)
        for f in self.inst.values():
            f.freeInstance()


def run_fmpy(path, commands: list[str]) -> list[str]:
    """Run ``commands`` through FMPy on the FMU file ``path``; one result line a command."""
    r = _Runner(path)
    try:
        return [r.run(c) for c in commands]
    finally:
        r.close()


def run_sanitized(exe: Path, commands: list[str], resources: str = "") -> list[str]:
    """Run ``commands`` through the sanitized C driver ``exe``; one result line a command."""
    res = subprocess.run(
        [str(exe), resources],
        input="\n".join(commands) + "\n",
        capture_output=True,
        text=True,
        timeout=300,
        env={"ASAN_OPTIONS": "detect_leaks=1", "UBSAN_OPTIONS": "print_stacktrace=1"},
    )
    assert res.returncode == 0, res.stderr[-4000:]
    return res.stdout.splitlines()
