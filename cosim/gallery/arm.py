"""Figure helpers of Part I (chapters 2-4): shipped reaches, curves and metric notes."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..arm_case import DATA, FAST, load_case, run_case
from .figure import Curve

__all__ = ["shipped_run", "table_ref", "reach_curve", "metric_notes", "use_engine", "ENGINES"]

#: engines of the arm reaches: the Python reference, or the two FMUs co-simulated
ENGINES = ("python", "fmu")
_ENGINE = {"name": "python", "fmus": "build/fmus"}


def use_engine(name: str, fmus="build/fmus") -> None:
    """Make the figures' reaches run on ``name`` (``"python"``: :mod:`arm`; ``"fmu"``:
    arm_plant + arm_controller through the generic master, FMUs built into ``fmus``)."""
    if name not in ENGINES:
        raise ValueError(f"engine = {name!r}: expected one of {ENGINES}")
    _ENGINE.update(name=name, fmus=str(fmus))


def shipped_run(name: str, overrides: tuple = (), fast: bool = False):
    """Run the shipped case ``data/arm/<name>.toml`` with overrides on the engine chosen
    by :func:`use_engine` (cached per process and engine, so figures that share a reach
    compute it once); returns ``(arm, traj, summary)``."""
    return _shipped_run(name, tuple(overrides), fast, _ENGINE["name"], _ENGINE["fmus"])


@lru_cache(maxsize=128)
def _shipped_run(name, overrides, fast, engine, fmus):
    extra = FAST if fast else ()
    case = load_case(DATA / "arm" / f"{name}.toml", list(overrides) + list(extra))
    return run_case(case, engine, fmus)


def table_ref(table: str, key: str) -> str:
    """A ``--set`` value referencing ``data/thesis/<table>.toml#<key>`` by absolute path."""
    return '"' + str(DATA / "thesis" / f"{table}.toml") + "#" + key + '"'


def reach_curve(series: str, traj, quantities=("x_e", "y_e", "speed"), t_max=None):
    """A :class:`cosim.gallery.figure.Curve` of a reach against time: end-effector ``x_e``,
    ``y_e`` (m), ``speed`` (m/s) and joint angles ``q1..`` (deg) as asked."""
    w = slice(None) if t_max is None else traj.t <= t_max + 1e-12
    cols = {
        "x_e": traj.x[:, 0],
        "y_e": traj.x[:, 1],
        "speed": traj.speed,
        "vx_e": traj.v[:, 0],
        "vy_e": traj.v[:, 1],
    }
    for j in range(traj.q.shape[1]):
        cols[f"q{j + 1}"] = np.degrees(traj.q[:, j])
    y = {}
    for qn in quantities:
        src, _, dst = qn.partition(":")
        y[dst or src] = cols[src][w]
    return Curve(series, traj.t[w], y)


def metric_notes(
    prefix: str,
    summary: dict,
    keys=(
        "straightness",
        "peak_to_mean",
        "accel_decel_ratio",
        "peak_fraction",
        "bell_peak_fraction",
        "n_peaks",
        "settling_time",
        "bell_end",
        "movement_end",
        "t_peak",
        "log_dimensionless_jerk",
    ),
) -> dict:
    """Selected summary metrics as figure notes named ``<prefix>.<metric>``."""
    return {f"{prefix}.{k}": summary[k] for k in keys}
