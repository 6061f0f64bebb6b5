"""Shared runs of the FEM figures (Figs 5.9-5.13, 6.3, 6.5): the 16 N separation of
Table 5.2 (``data/fem/cases/separation.toml``) with a fully laminated, a partially
laminated and a solid armature, each computed once per process.

``fast=True`` uses a coarser mesh (``h_skin`` 0.25 mm, still two elements per skin depth
at 4 ms), a 0.4 ms step and a 30 ms horizon (the largest drop of ``V_sens`` is at
21-22 ms); the full runs use the curated case as it is (60 ms, 0.2 ms step).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

from .figure import Curve

__all__ = ["CASE", "ARMATURES", "separation", "runs", "curves", "findings", "t_load"]

CASE = Path(__file__).resolve().parents[2] / "data" / "fem" / "cases" / "separation.toml"
ARMATURES = (("fully laminated", "laminated"), ("partially laminated", "partial"),
             ("solid", "solid"))
FAST = ("mesh.h_core=2e-3", "mesh.h_air=1.6e-2", "mesh.h_skin=2.5e-4", "mesh.skin_time=4e-3",
        "run.stop_time=0.03", "solver.step=4e-4", "run.output_interval=4e-4")


def case(armature: str, fast: bool, extra: tuple = ()) -> dict:
    """The checked separation case for one armature."""
    from ..fem_case import load_case

    return load_case(CASE, (f"materials.armature={armature}",) + (FAST if fast else ()) + extra)


@lru_cache(maxsize=None)
def separation(armature: str, fast: bool, extra: tuple = ()):
    """:class:`cosim.fem_case.FemRun` of the separation with ``armature``."""
    from ..fem_case import simulate

    return simulate(case(armature, fast, extra))


def runs(fast: bool):
    """(legend, armature, FemRun) for the three armatures."""
    return [(label, arm, separation(arm, fast)) for label, arm in ARMATURES]


def t_load(fast: bool) -> float:
    """Start of the 16 N load (s)."""
    return float(case("solid", fast)["load"]["t_start"])


def curves(fast: bool, quantities: dict) -> list[Curve]:
    """One curve per armature; ``quantities`` maps a CSV column to a results.csv column
    or to ``fn(table) -> array``; the x-axis is the time (s)."""
    out = []
    for label, _, fr in runs(fast):
        y = {q: (np.asarray(fn(fr.table)) if callable(fn) else fr.table[fn])
             for q, fn in quantities.items()}
        out.append(Curve(label, fr.time, y))
    return out


def _crossing(t, y, level) -> float:
    """First time after which ``y`` (falling) is below ``level`` (linear interpolation)."""
    idx = np.nonzero(y <= level)[0]
    if idx.size == 0:
        return float("nan")
    j = idx[0]
    if j == 0:
        return float(t[0])
    return float(t[j - 1] + (y[j - 1] - level) * (t[j] - t[j - 1]) / (y[j - 1] - y[j]))


@lru_cache(maxsize=None)
def findings(fast: bool) -> dict:
    """The measured chapter-5 findings per armature (SI units).

    * ``dip_V``: largest drop of ``V_sens`` below its stand-by value, and its time;
    * ``dip_5ms_V``: the drop 5 ms after the load starts (the initial gradient);
    * ``x_eddy_at_dip_m``: ``x_eddy`` at the laminated armature's largest drop, and its
      increase over the laminated value (the eddy part; the laminated ``x_eddy`` is the
      leakage part);
    * ``flux_lag_s``: how much later the FEM flux falls half-way (from stand-by to its
      value at the end of the run) than the ideal flux ``phi_fl`` of eq. 5.36.
    """
    rs = runs(fast)
    tl = t_load(fast)
    lam = rs[0][2]
    t = lam.time
    j_ref = int(np.argmin(lam.table["V_sens"]))
    out = {}
    for label, arm, fr in rs:
        T = fr.table
        V = T["V_sens"]
        j = int(np.argmin(V))
        k5 = int(np.argmin(abs(fr.time - (tl + 5e-3))))
        phi, pfl = T["phi"], T["phi_fl"]
        half = 0.5 * (phi[0] + phi[-1])
        half_fl = 0.5 * (pfl[0] + pfl[-1])
        eb = fr.res.energy_balance()
        out[arm] = {
            "dip_V": float(V[0] - V[j]), "t_dip_s": float(fr.time[j]),
            "dip_5ms_V": float(V[0] - V[k5]),
            "x_eddy_at_dip_m": float(T["x_eddy"][j_ref]),
            "x_eddy_eddy_part_m": float(T["x_eddy"][j_ref] - lam.table["x_eddy"][j_ref]),
            "x_eddy_aux_at_dip_m": float(T["x_eddy_aux"][j_ref]),
            "i_eddy_aux_max_A": float(np.max(abs(T["i_eddy_aux"] - T["i_eddy_aux"][0]))),
            "flux_lag_s": _crossing(fr.time, phi, half) - _crossing(fr.time, pfl, half_fl),
            "x_at_dip_m": float(T["x"][j_ref]),
            "E_eddy_J": eb["E_eddy"], "energy_rel_mismatch": eb["rel_mismatch"],
        }
    out["t_ref_s"] = float(t[j_ref])
    return out


def notes(fast: bool, keys=("dip_V", "dip_5ms_V", "x_eddy_at_dip_m", "flux_lag_s")) -> dict:
    """Flat ``"armature: key"`` notes of :func:`findings` for a figure."""
    f = findings(fast)
    out = {f"{arm}: {k}": f[arm][k] for _, arm in ARMATURES for k in keys}
    out["dip ratio solid/laminated"] = f["solid"]["dip_V"] / f["laminated"]["dip_V"]
    out["t_ref_s (largest laminated dip)"] = f["t_ref_s"]
    return out
