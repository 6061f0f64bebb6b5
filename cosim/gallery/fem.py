"""Shared runs of the FEM figures (Figs 5.9-5.13, 6.3, 6.5): the 16 N separation of
Table 5.2 (``data/fem/cases/separation.toml``), each computed once per process.

Figs 5.9-5.13 vary the lamination of the whole conductor, core and armature together,
as the thesis's Chapter 5 did (lines 1756-1788: "as the lamination is eliminated from
the conductor structure"): fully laminated, partially laminated, solid
(``whole=True``, the default of :func:`runs`, :func:`curves`, :func:`findings`,
:func:`notes`). Chapter 6 (Figs 6.3, 6.5; thesis line 2221) has a solid armature on a
laminated core: :func:`separation` and :func:`case` default to the laminated core, and
``whole=False`` gives the armature-only set of the three.

``fast=True`` uses a coarser mesh (``h_skin`` 0.25 mm, still two elements per skin depth
at 4 ms), a 0.4 ms step and a 30 ms horizon (the largest drop of ``V_sens`` is at
21-22 ms); the full runs use the curated case as it is (60 ms, 0.2 ms step).
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np

from .figure import Curve

__all__ = ["CASE", "ARMATURES", "separation", "runs", "curves", "findings", "t_load", "notes", "ratio_notes"]

CASE = Path(__file__).resolve().parents[2] / "data" / "fem" / "cases" / "separation.toml"
ARMATURES = (("fully laminated", "laminated"), ("partially laminated", "partial"), ("solid", "solid"))
FAST = (
    "mesh.h_core=2e-3",
    "mesh.h_air=1.6e-2",
    "mesh.h_skin=2.5e-4",
    "mesh.skin_time=4e-3",
    "run.stop_time=0.03",
    "solver.step=4e-4",
    "run.output_interval=4e-4",
)


def case(armature: str, fast: bool, extra: tuple = (), core: str = "laminated") -> dict:
    """The checked separation case for one armature and core lamination."""
    from ..fem_case import load_case

    return load_case(
        CASE, (f"materials.armature={armature}", f"materials.core={core}") + (FAST if fast else ()) + extra
    )


@cache
def separation(armature: str, fast: bool, extra: tuple = (), core: str = "laminated"):
    """:class:`cosim.fem_case.FemRun` of the separation with ``armature`` and ``core``."""
    from ..fem_case import simulate

    return simulate(case(armature, fast, extra, core))


def runs(fast: bool, whole: bool = True):
    """(legend, lamination, FemRun) for the three laminations: of the whole conductor
    (``whole``, Chapter 5) or of the armature on a laminated core."""
    return [
        (label, arm, separation(arm, fast, core=arm if whole else "laminated")) for label, arm in ARMATURES
    ]


def t_load(fast: bool) -> float:
    """Start of the 16 N load (s)."""
    return float(case("solid", fast)["load"]["t_start"])


def curves(fast: bool, quantities: dict, whole: bool = True) -> list[Curve]:
    """One curve per lamination (of the whole conductor if ``whole``); ``quantities``
    maps a CSV column to a results.csv column or to ``fn(table) -> array``; the x-axis is
    the time (s)."""
    out = []
    for label, _, fr in runs(fast, whole):
        y = {q: (np.asarray(fn(fr.table)) if callable(fn) else fr.table[fn]) for q, fn in quantities.items()}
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


def _of_supply(fr, eb) -> float:
    """Energy mismatch (J) over the supply's energy ``int V_sup i dt`` (J) (-)."""
    c = fr.res.columns
    V = float(case("laminated", False)["circuit"]["V_sup"])  # every run's: no extra
    E_sup = float(np.sum(np.diff(fr.res.time) * V * c["i"][1:]))
    return eb["rel_mismatch"] * max(abs(eb["E_in"]), abs(eb["E_mech"])) / E_sup


@cache
def findings(fast: bool, whole: bool = True) -> dict:
    """The measured chapter-5 findings per lamination (of the whole conductor if
    ``whole``, else of the armature on a laminated core; SI units).

    * ``dip_V``: largest drop of ``V_sens`` below its stand-by value, and its time;
    * ``dip_5ms_V``: the drop 5 ms after the load starts (the initial gradient);
    * ``x_eddy_at_dip_m``: ``x_eddy`` at the laminated armature's largest drop, and its
      increase over the laminated value (the eddy part; the laminated ``x_eddy`` is the
      leakage part);
    * ``flux_lag_s``: how much later the FEM flux falls half-way (from stand-by to its
      value at the end of the run) than the ideal flux ``phi_fl`` of eq. 5.36;
    * ``energy_rel_mismatch`` (of the coil-terminal input) and
      ``energy_mismatch_of_supply`` (of ``int V_sup i dt``).
    """
    rs = runs(fast, whole)
    tl = t_load(fast)
    lam = rs[0][2]
    t = lam.time
    j_ref = int(np.argmin(lam.table["V_sens"]))
    out = {}
    for _label, arm, fr in rs:
        T = fr.table
        V = T["V_sens"]
        j = int(np.argmin(V))
        k5 = int(np.argmin(abs(fr.time - (tl + 5e-3))))
        phi, pfl = T["phi"], T["phi_fl"]
        half = 0.5 * (phi[0] + phi[-1])
        half_fl = 0.5 * (pfl[0] + pfl[-1])
        eb = fr.res.energy_balance()
        out[arm] = {
            "dip_V": float(V[0] - V[j]),
            "t_dip_s": float(fr.time[j]),
            "dip_5ms_V": float(V[0] - V[k5]),
            "x_eddy_at_dip_m": float(T["x_eddy"][j_ref]),
            "x_eddy_eddy_part_m": float(T["x_eddy"][j_ref] - lam.table["x_eddy"][j_ref]),
            "x_eddy_aux_at_dip_m": float(T["x_eddy_aux"][j_ref]),
            "i_eddy_aux_max_A": float(np.max(abs(T["i_eddy_aux"] - T["i_eddy_aux"][0]))),
            "flux_lag_s": _crossing(fr.time, phi, half) - _crossing(fr.time, pfl, half_fl),
            "x_at_dip_m": float(T["x"][j_ref]),
            "E_eddy_J": eb["E_eddy"],
            "energy_rel_mismatch": eb["rel_mismatch"],
            "energy_mismatch_of_supply": _of_supply(fr, eb),
        }
    out["t_ref_s"] = float(t[j_ref])
    return out


def notes(
    fast: bool, keys=("dip_V", "dip_5ms_V", "x_eddy_at_dip_m", "flux_lag_s"), whole: bool = True
) -> dict:
    """Flat ``"lamination: key"`` notes of :func:`findings` for a figure (the whole
    conductor's), with the solid/laminated dip ratio of the whole conductor and of the
    armature alone."""
    f = findings(fast, whole)
    out = {f"{arm}: {k}": f[arm][k] for _, arm in ARMATURES for k in keys}
    out["dip ratio solid/laminated"] = f["solid"]["dip_V"] / f["laminated"]["dip_V"]
    a = findings(fast, False)
    out["dip ratio solid/laminated, armature only (laminated core)"] = (
        a["solid"]["dip_V"] / a["laminated"]["dip_V"]
    )
    out["t_ref_s (largest laminated dip)"] = f["t_ref_s"]
    return out


def ratio_notes(fast: bool) -> dict:
    """The solid/laminated dip ratio table as flat notes (:mod:`cosim.fem_lamination`).

    Full: every start of :data:`cosim.fem_lamination.STARTS`, both variants, on the
    meshes ``mesh.refine`` = 0, 1, 2, with the observed order and the Richardson limit
    (several minutes). Fast: the curated 100 um start from the figures' own coarse runs.
    """
    from .. import fem_lamination as fl

    if fast:
        w, a = findings(True, True), findings(True, False)
        lam = w["laminated"]["dip_V"]
        tag = "fast: the figures' coarse 30 ms runs"
        return {
            f"ratio | open_100um | armature only | {tag}": a["solid"]["dip_V"] / lam,
            f"ratio | open_100um | armature + core | {tag}": w["solid"]["dip_V"] / lam,
        }
    out = {}
    for start, row in fl.table().items():
        for v in fl.VARIANTS:
            e = row[v]
            for k, r in zip(row["refine"], e["ratio"]):
                out[f"ratio | {start} | {v} | refine {k}"] = r
            out[f"ratio | {start} | {v} | observed order"] = e["order"]
            out[f"ratio | {start} | {v} | extrapolated"] = e["limit"]
    return out
