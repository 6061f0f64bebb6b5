"""Comparison of two result files (co-simulation against reference, FEM against lumped).

Columns are matched by their variable name: ``coil.i`` (co-simulation) matches ``i``
(reference, FEM). The second run is interpolated onto the first's time points over their
common time span; each quantity gets the largest tolerance-band error
(:func:`cosim.agreement.band_error`) as a fraction of the first run's range.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .agreement import band_error
from .results import read_results

__all__ = ["Comparison", "compare_results", "variable_name"]


def variable_name(column: str) -> str:
    """``"coil.i"`` -> ``"i"``; a bare name stays as it is."""
    return column.rsplit(".", 1)[-1]


@dataclass(frozen=True)
class Comparison:
    """Per quantity: ``error`` (fraction of the first run's range) and ``abs_error``
    (largest band distance, in the quantity's unit); ``time`` and the two signals on it."""

    names: list[str]
    error: dict[str, float]
    abs_error: dict[str, float]
    time: np.ndarray
    first: dict[str, np.ndarray]
    second: dict[str, np.ndarray]


def _by_name(d: dict) -> dict[str, np.ndarray]:
    out = {}
    for col, v in d.items():
        if col != "time":
            out.setdefault(variable_name(col), v)
    return out


def compare_results(first: str | Path, second: str | Path, names=None, tau: float = 0.0) -> Comparison:
    """Compare ``second`` against ``first`` (two ``results.csv``).

    Parameters
    ----------
    names : sequence of str, optional
        Quantities to compare (default: every name present in both).
    tau : float
        Half-width of the time band, s (0: pointwise).
    """
    a, b = read_results(first), read_results(second)
    fa, fb = _by_name(a), _by_name(b)
    common = [n for n in fa if n in fb] if names is None else list(names)
    missing = [n for n in common if n not in fa or n not in fb]
    if missing:
        raise KeyError(f"not in both files: {', '.join(missing)}")
    t0, t1 = max(a["time"][0], b["time"][0]), min(a["time"][-1], b["time"][-1])
    keep = (a["time"] >= t0 - 1e-12) & (a["time"] <= t1 + 1e-12)
    t = a["time"][keep]
    err, abs_err, s1, s2 = {}, {}, {}, {}
    for n in common:
        r = fa[n][keep]
        x = np.interp(t, b["time"], fb[n])
        e = float(np.max(band_error(t, r, x, tau))) if t.size else float("nan")
        rng = float(np.ptp(r)) if t.size else 0.0
        abs_err[n], err[n] = e, (e / rng if rng > 0 else (0.0 if e == 0 else float("inf")))
        s1[n], s2[n] = r, x
    return Comparison(common, err, abs_err, t, s1, s2)
