"""Shared pieces of the lumped chapter-5 figures: coils from the thesis tables, one run
per legend entry, curves from run results."""

from __future__ import annotations

import numpy as np

from ..reference import simulate
from ..thesis_data import scenario, values
from .figure import Curve

__all__ = ["coil_of", "circuit_of", "run_curve", "time_to"]


def coil_of(name: str, **over) -> dict:
    """``[coil]`` keys of a thesis table (``table_5_1`` ...); the mass defaults to the
    table's, or 0.2 kg (Table 5.4's armature) where the table gives none."""
    v = values(name)
    c = {
        "N": float(v["N"]),
        "A_eq": v["A_eq"],
        "l": v["l"],
        "R_c": v["R_c"],
        "m": float(v.get("m", values("table_5_4")["m"])),
    }
    c.update(over)
    return c


def circuit_of(name: str, **over) -> dict:
    v = values(name)
    c = {"V_sup": v["V_sup"], "Z_x": v["Z_x"]}
    if "V_up" in v:
        c["V_up"] = v["V_up"]
    c.update(over)
    return c


def run_curve(where: str, series: str, columns: dict[str, str], t_from: float = 0.0, **sections):
    """Run the reference on a scenario built from ``sections``; returns (Curve, result).

    ``columns`` maps the figure's quantity names to results columns; the x-axis is the
    time since ``t_from``, s."""
    res = simulate(scenario(where, **sections))
    keep = res.time >= t_from - 1e-12
    curve = Curve(series, res.time[keep] - t_from, {q: res.columns[c][keep] for q, c in columns.items()})
    return curve, res


def time_to(t, y, level) -> float:
    """First time at which ``y`` reaches ``level`` (linear interpolation), or nan."""
    y = np.asarray(y)
    idx = np.nonzero(y >= level)[0]
    if idx.size == 0:
        return float("nan")
    j = idx[0]
    if j == 0:
        return float(t[0])
    return float(t[j - 1] + (level - y[j - 1]) * (t[j] - t[j - 1]) / (y[j] - y[j - 1]))
