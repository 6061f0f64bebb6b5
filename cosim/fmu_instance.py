"""One FMI 2.0 co-simulation instance on FMPy's raw ``FMU2Slave``, with typed get/set by
variable name and one-line errors for a missing or broken FMU."""

from __future__ import annotations

import shutil
from pathlib import Path

from .errors import UserError

__all__ = ["FMUError", "Instance", "check_fmu"]

REBUILD = "rebuild it with `selfsense fmus build --out {out}`"


class FMUError(UserError):
    """A missing, broken or outdated FMU, or a failing FMI call (one line)."""


def check_fmu(path: str | Path, needs: tuple[str, ...] = (), model: str | None = None):
    """The model description of ``path``; raises :class:`FMUError` naming the file and how
    to rebuild it if the file is missing, unreadable, or lacks a variable in ``needs``,
    and what it is if it is another model than ``model`` (a foreign FMU is never
    offered for overwriting)."""
    from fmpy import read_model_description

    path = Path(path)
    how = REBUILD.format(out=path.parent)
    if not path.is_file():
        raise FMUError(f"FMU {path} is missing: {how}")
    try:
        md = read_model_description(str(path), validate=False)
    except Exception as exc:  # fmpy raises plain Exception / zipfile / lxml errors
        raise FMUError(f"FMU {path} is broken ({type(exc).__name__}: {exc}): {how}") from None
    if md.coSimulation is None:
        raise FMUError(f"FMU {path} has no co-simulation interface: {how}")
    if model is not None and md.modelName != model:
        raise FMUError(
            f"FMU {path} is the model {md.modelName!r}, not selfsense's {model!r}: "
            f"give --fmus a folder of FMUs built by `selfsense fmus build`"
        )
    names = {v.name for v in md.modelVariables}
    missing = [n for n in needs if n not in names]
    if missing:
        raise FMUError(
            f"FMU {path} is outdated (no variable {', '.join(missing)}): "
            f"rebuild it with `selfsense fmus build --force --out {path.parent}`"
        )
    return md


class Instance:
    """An instantiated FMU.

    Parameters
    ----------
    path : path-like
        The ``.fmu`` file.
    name : str
        Instance name (used in messages and results columns).
    """

    def __init__(self, path: str | Path, name: str):
        from fmpy import extract
        from fmpy.fmi2 import FMU2Slave

        self.path, self.name = Path(path), name
        self.md = check_fmu(path)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.messages: list[str] = []
        self._dir = extract(str(path))
        try:
            self.fmu = FMU2Slave(
                guid=self.md.guid,
                unzipDirectory=self._dir,
                modelIdentifier=self.md.coSimulation.modelIdentifier,
                instanceName=name,
            )
            from fmpy.fmi2 import (
                calloc,
                fmi2CallbackAllocateMemoryTYPE,
                fmi2CallbackFreeMemoryTYPE,
                fmi2CallbackFunctions,
                fmi2CallbackLoggerTYPE,
                free,
            )

            def log(env, inst, status, category, message):
                self.messages.append(message.decode(errors="replace"))

            cb = fmi2CallbackFunctions()
            cb.logger = fmi2CallbackLoggerTYPE(log)
            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            self._callbacks = cb  # keep the ctypes callbacks alive
            self.fmu.instantiate(callbacks=cb, loggingOn=False)
        except Exception as exc:
            shutil.rmtree(self._dir, ignore_errors=True)
            raise FMUError(
                f"FMU {path} cannot be loaded ({exc}): " + REBUILD.format(out=self.path.parent)
            ) from None
        self._live = True
        self.started = False  # set by the master after fmi2ExitInitializationMode

    def vr(self, names) -> list[int]:
        return [self.vars[n].valueReference for n in names]

    def set(self, values: dict) -> None:
        """Set variables by name; the FMI type comes from the model description."""
        groups: dict[str, tuple[list, list]] = {}
        for n, v in values.items():
            var = self.vars.get(n)
            if var is None:
                raise FMUError(
                    f"FMU {self.path} has no variable {n}: "
                    f"rebuild it with `selfsense fmus build --force --out {self.path.parent}`"
                )
            vrs, vals = groups.setdefault(var.type, ([], []))
            vrs.append(var.valueReference)
            vals.append(v)
        for typ, (vrs, vals) in groups.items():
            if typ == "Real":
                self.fmu.setReal(vrs, [float(x) for x in vals])
            elif typ in ("Integer", "Enumeration"):
                self.fmu.setInteger(vrs, [int(x) for x in vals])
            elif typ == "Boolean":
                self.fmu.setBoolean(vrs, [bool(x) for x in vals])
            else:
                self.fmu.setString(vrs, [str(x) for x in vals])

    def _raw(self, fname: str):
        """The FMU's own ``fname`` (FMPy's ctypes function, without its logging wrapper)
        and a check that raises FMPy's ``FMICallException`` on an error status."""
        from fmpy.fmi1 import FMICallException

        fn = self.fmu._functions[fname]
        comp = self.fmu.component

        def call(*args):
            status = fn(comp, *args)
            if status > 1:  # fmi2Discard, fmi2Error, fmi2Fatal
                raise FMICallException(function=fname, status=status)

        return call

    def _typed(self, names):
        """(type, positions, ctypes value-reference array, ctypes value array) per FMI type."""
        from fmpy.fmi2 import fmi2Boolean, fmi2Integer, fmi2Real, fmi2ValueReference

        ctype = {"Real": fmi2Real, "Integer": fmi2Integer, "Enumeration": fmi2Integer, "Boolean": fmi2Boolean}
        typed: dict[str, tuple[list, list]] = {}
        for j, n in enumerate(names):
            var = self.vars[n]
            if var.type not in ctype:
                raise FMUError(f"FMU {self.path}: {n} is a {var.type}; expected a number or Boolean")
            typed.setdefault(var.type, ([], []))
            typed[var.type][0].append(j)
            typed[var.type][1].append(var.valueReference)
        return [
            (t, idx, (fmi2ValueReference * len(vrs))(*vrs), (ctype[t] * len(vrs))())
            for t, (idx, vrs) in typed.items()
        ]

    def getter(self, names):
        """A fast function returning the Real/Integer/Boolean ``names`` as floats, in order
        (one raw FMI call per type into preallocated arrays)."""
        fn = {
            "Real": "fmi2GetReal",
            "Integer": "fmi2GetInteger",
            "Enumeration": "fmi2GetInteger",
            "Boolean": "fmi2GetBoolean",
        }
        parts = [(idx, vr, val, len(idx), self._raw(fn[t])) for t, idx, vr, val in self._typed(names)]
        out = [0.0] * len(names)

        def get():
            for idx, vr, val, n, call in parts:
                call(vr, n, val)
                for j, v in zip(idx, val):
                    out[j] = float(v)
            return list(out)

        return get

    def setter(self, names):
        """A fast function setting the Real/Integer/Boolean ``names`` from a sequence of
        numbers in that order (Booleans from truth values)."""
        fn = {
            "Real": "fmi2SetReal",
            "Integer": "fmi2SetInteger",
            "Enumeration": "fmi2SetInteger",
            "Boolean": "fmi2SetBoolean",
        }
        conv = {"Real": float, "Integer": int, "Enumeration": int, "Boolean": lambda v: int(bool(v))}
        parts = [
            (idx, vr, val, len(idx), conv[t], self._raw(fn[t])) for t, idx, vr, val in self._typed(names)
        ]

        def put(values):
            for idx, vr, val, n, c, call in parts:
                for k, j in enumerate(idx):
                    val[k] = c(values[j])
                call(vr, n, val)

        return put

    def stepper(self, no_set_prior: bool = True):
        """A fast ``doStep(t, H)`` (a raw ``fmi2DoStep``); ``no_set_prior`` is its
        noSetFMUStatePriorToCurrentPoint: False where the master may restore an earlier
        state."""
        call = self._raw("fmi2DoStep")
        flag = 1 if no_set_prior else 0

        def do_step(t: float, H: float) -> None:
            call(t, H, flag)

        return do_step

    def last_message(self) -> str:
        """The FMU's last logged message (or an empty string)."""
        return self.messages[-1] if self.messages else ""

    def close(self) -> None:
        """Terminate (if possible), free the instance and remove its unzipped copy."""
        if not self._live:
            return
        self._live = False
        try:
            if self.started:
                try:
                    self.fmu.terminate()
                except Exception:  # an instance in the error state cannot terminate; free it anyway
                    pass
            self.fmu.freeInstance()
        finally:
            shutil.rmtree(self._dir, ignore_errors=True)
