"""libcosim (through libcosimpy) as a second, independent master: its own SSP loader and
fixed-step (Jacobi) algorithm, sampled after every step with its last-value observer."""

from __future__ import annotations

import numpy as np
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

__all__ = ["run_ssp", "run_alone"]

log_output_level(CosimLogLevel.WARNING)  # libcosim logs every FMI Library parse step otherwise


def _ns(t: float) -> int:
    return int(round(t * 1e9))  # libcosim's clock counts integer nanoseconds


def _text(x):
    return x.decode() if isinstance(x, bytes) else x


def _sampler(ex, obs, columns: dict):
    """A function returning the values of ``{"instance.variable": type}`` now."""
    index = {_text(s.name): s.index for s in ex.slave_infos()}
    refs = {n: {_text(v.name): v.reference for v in ex.slave_variables(i)} for n, i in index.items()}
    get = {
        "Real": obs.last_real_values,
        "Integer": obs.last_integer_values,
        "Boolean": obs.last_boolean_values,
    }
    plan = []
    for col, typ in columns.items():
        inst, var = col.split(".", 1)
        plan.append((get[typ], index[inst], refs[inst][var]))
    return lambda: [float(fn(i, [r])[0]) for fn, i, r in plan]


def run_ssp(ssp, step: float, n_steps: int, columns: dict) -> dict:
    """Run ``ssp`` with libcosim's SSP loader at ``step`` s for ``n_steps`` steps.

    ``columns`` maps ``"instance.variable"`` to its FMI type; returns the values after
    each step (row k at t = (k + 1) step), as ``{column: array}``.
    """
    ex = CosimExecution.from_ssp_file(str(ssp), step_size=_ns(step))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    sample = _sampler(ex, obs, columns)
    rows = []
    for _ in range(n_steps):
        assert ex.step(), "libcosim step failed"
        rows.append(sample())
    data = np.array(rows, dtype=float)
    return {c: data[:, j] for j, c in enumerate(columns)}


def run_alone(fmu, instance: str, step: float, stop: float) -> bool:
    """Simulate one FMU alone (default start values) to ``stop``; True on success."""
    ex = CosimExecution.from_step_size(_ns(step))
    ex.add_local_slave(CosimLocalSlave(str(fmu), instance))
    return bool(ex.simulate_until(_ns(stop)))
