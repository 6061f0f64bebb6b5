"""Laminated against solid armature, FEM and the calibrated lumped coil side by side
(``selfsense compare laminated solid``).

For every held-out profile run for both armatures (:mod:`cosim.validate_profiles`): the
V_sens dip (before any activation), the detection times from the load onset (the 120 mV
threshold below V_sb, and the GLR of Section 5.4 with h = 50, M = 20, sigma = 5 mV
assumed as in the shipped scenarios, theta0 = V_sb, sampled every 0.1 ms, linear
between the 0.2 ms output samples, noise-free; :func:`cosim.validate.glr_alarm`), x_max
and the held verdict (the armature back at or below its start opening at the end of
the run: never left, or recovered), from the stored FEM curve and from the calibrated
coil coupled (the monolithic reference; the co-simulation agrees with it to 0.5 % on
the shipped scenarios, ``tests/cosim/test_run_vs_reference.py``). Besides: the smallest
stand-by current that holds a load at contact, from the FEM static tables (the same
for both armatures: magnetostatics does not see the conductivity; before the armature
moves, the eddy currents do not change the holding force).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = ["armature_rows", "holding_current", "write_comparison"]


def _summary(t, V, x, t0: float, t_act: float) -> dict:
    from .validate import _alarm, glr_alarm

    pre = t < t_act - 1e-9 if t_act >= 0 else np.ones(t.size, bool)
    return {
        "dip_V": float(V[0] - V[pre].min()),
        "t_threshold_ms": (_alarm(t, V, V[0]) - t0) * 1e3,
        "t_glr_ms": (glr_alarm(t, V, t0) - t0) * 1e3,
        "x_max_mm": float(x.max()) * 1e3,
        "held": bool(x[-1] <= x[0] + 1e-6),
    }


def armature_rows(first: str = "laminated", second: str = "solid") -> list[dict]:
    """One row per (profile, armature, engine) on the profiles run for both armatures.

    Parameters
    ----------
    first, second : str
        Armature variants (``laminated``, ``solid``: those with a calibrated coil).
    """
    from .results import read_results
    from .validate import ACTIVATIONS, _coil, _coupled, is_calibrated
    from .validate_profiles import PROFILES, load_profile_case, stored_path

    rows = []
    for name, prof in PROFILES.items():
        if not {first, second} <= set(prof.variants):
            continue
        for v in (first, second):
            case = load_profile_case(prof, v)
            fem = read_results(stored_path(prof, v))
            t, x_s = fem["time"], float(case["geometry"]["x"])
            t0 = float(case["solver"]["hold_until"]) or float(case["load"]["t_start"])
            act = case["circuit"]["activation"] in ACTIVATIONS
            t_act = float(case["solver"]["t_activate"]) if act else -1.0
            coil = next(c for c in ("table", "table+cells") if is_calibrated(v, c))
            lum = _coupled(_coil(v, coil, x_s, case), case, t)
            runs = (("FEM", fem["V_sens"], fem["x"]), (f"lumped {coil}", lum["V_sens"], lum["x"] + x_s))
            for engine, V, x in runs:
                head = {"profile": name, "armature": v, "engine": engine}
                rows.append({**head, **_summary(t, V, x, t0, t_act)})
    return rows


def holding_current(F: float, table: Path | None = None, x: float = 0.0) -> float:
    """Smallest stand-by current (A) whose static force at opening ``x`` is ``F`` (N).

    Parameters
    ----------
    F : float
        Load, N.
    table : Path, optional
        FEM static table (default the linear one, ``data/fem/tables_linear.csv``).
    x : float
        Opening, m (default contact).
    """
    from scipy.optimize import brentq

    from .lumped.coil_table import load_table_law
    from .validate import TABLE

    law = load_table_law(TABLE if table is None else table)
    i_hi = float(law.i[-1])
    if law.force(x, i_hi) < F:
        return math.nan
    return float(brentq(lambda i: law.force(x, i) - F, 1e-9, i_hi, xtol=1e-12))


def write_comparison(rows, out: Path, loads=(16.0, 60.0, 1400.0)) -> str:
    """Write ``armatures.csv`` and ``armatures.md`` into ``out``; returns the Markdown.

    Parameters
    ----------
    rows : list of dict
        From :func:`armature_rows`.
    out : Path
        Folder.
    loads : sequence of float
        Loads (N) of the holding-current table.
    """
    from .results import atomic_path
    from .validate import GLR, ROOT

    keys = list(rows[0])

    def fmt(v):
        if isinstance(v, bool):
            return "yes" if v else "no"
        if isinstance(v, float):
            return "-" if math.isnan(v) else f"{v:.4g}"
        return str(v)

    out.mkdir(parents=True, exist_ok=True)
    with atomic_path(out / "armatures.csv") as tmp:
        body = "".join(",".join(fmt(r[k]) for k in keys) + "\n" for r in rows)
        tmp.write_text(",".join(keys) + "\n" + body)
    bh = ROOT / "data" / "fem" / "tables_bh.csv"
    lines = [
        "# selfsense compare laminated solid: FEM and the calibrated lumped coil",
        "",
        f"Detection times from the load onset (threshold 120 mV; GLR h = {GLR['h']:g}, "
        f"M = {GLR['M']}, sigma = {GLR['sigma'] * 1e3:g} mV), sampled every "
        f"{GLR['T_s'] * 1e3:g} ms; held: the armature at or below its start opening at the end of the run.",
        "",
        "| " + " | ".join(keys) + " |",
        "|" + "---|" * len(keys),
        *("| " + " | ".join(fmt(r[k]) for k in keys) + " |" for r in rows),
        "",
        "Smallest stand-by current holding a load at contact (FEM statics; both armatures):",
        "",
        "| load (N) | linear materials (mA) | B-H materials (mA) |",
        "|---|---|---|",
        *(f"| {F:g} | {holding_current(F) * 1e3:.4g} | {holding_current(F, bh) * 1e3:.4g} |" for F in loads),
    ]
    md = "\n".join(lines) + "\n"
    with atomic_path(out / "armatures.md") as tmp:
        tmp.write_text(md)
    return md
