"""Laminated against solid: the largest sensing-voltage dip per start, conductor and mesh.

The thesis (Section 5.3, line 1788): "The maximum change in the sensing voltage for a
solid conductor is almost half of that in the fully-laminated conductor". Chapter 5
varies the lamination of the whole conductor, core and armature; Chapter 6 has a solid
armature on a laminated core. This module measures ``dip(solid) / dip(laminated)`` for
both readings ("armature only": solid armature, laminated core; "armature + core": both
solid) and for each start of :data:`STARTS` (curated cases under ``data/fem/cases/``),
on a mesh sequence ``h, h/2, h/4`` (:data:`BASE_MESH` refined ``mesh.refine`` times),
with the observed order of convergence.

The dip is the largest drop of ``V_sens`` below the same conductor's held armature
(the motion signal): for a stand-by start the held state is static, so the held curve
is ``V_sens(0)``; for the zero-field start it is the held switch-on (the same case with
``solver.hold_until = run.stop_time``).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = [
    "CASES",
    "STARTS",
    "CONDUCTORS",
    "VARIANTS",
    "BASE_MESH",
    "case",
    "largest_dip",
    "ratios",
    "observed",
    "table",
    "markdown",
    "source_study",
    "R_C",
]

CASES = Path(__file__).resolve().parents[1] / "data" / "fem" / "cases"

#: start -> (case file, description)
STARTS = {
    "open_100um": ("separation.toml", "100 um open, 21.6 mA (Z_x = 500 ohm)"),
    "contact_Zx1100": ("separation_contact_1100.toml", "contact, 10.4 mA (Z_x = 1100 ohm)"),
    "contact_Zx3000": ("separation_contact_3000.toml", "contact, 3.9 mA (Z_x = 3000 ohm)"),
    "zero_field": ("fall_zero_field.toml", "contact, zero field, 16 N from t = 0"),
}

#: conductor -> (materials.armature, materials.core)
CONDUCTORS = {
    "laminated": ("laminated", "laminated"),
    "solid armature": ("solid", "laminated"),
    "solid conductor": ("solid", "solid"),
}

#: ratio variant -> the solid conductor divided by the laminated one
VARIANTS = {"armature only": "solid armature", "armature + core": "solid conductor"}

#: coarsest mesh of the sequence (``mesh.refine`` = 0); refine 1 is close to the default
BASE_MESH = ("mesh.h_core=2e-3", "mesh.h_air=1.6e-2", "mesh.h_skin=2.5e-4", "mesh.skin_time=4e-3")


def case(start: str, conductor: str, refine: int, extra: tuple = ()) -> dict:
    """The checked case of ``start`` with ``conductor`` on mesh level ``refine``."""
    from .fem_case import load_case

    arm, core = CONDUCTORS[conductor]
    return load_case(
        CASES / STARTS[start][0],
        BASE_MESH
        + (f"mesh.refine={refine}", f"materials.armature={arm}", f"materials.core={core}")
        + tuple(extra),
    )


def largest_dip(c: dict) -> dict:
    """Largest drop of ``V_sens`` below the held armature (V), its time (s), the drop 5
    ms after the load starts (V) and the run's energy mismatch (-).

    Parameters
    ----------
    c : dict
        A checked moving FEM case.
    """
    from .fem_case import simulate

    fr = simulate(c)
    V = fr.table["V_sens"]
    if c["run"]["initial"] == "standby":
        held = np.full_like(V, V[0])
    else:
        held_case = dict(c, solver=dict(c["solver"], hold_until=c["run"]["stop_time"]))
        held = simulate(held_case).table["V_sens"]
    drop = held - V
    j = int(np.argmax(drop))
    k5 = int(np.argmin(abs(fr.time - (c["load"]["t_start"] + 5e-3))))
    return {
        "dip_V": float(drop[j]),
        "t_dip_s": float(fr.time[j]),
        "dip_5ms_V": float(drop[k5]),
        "at_end": j == V.size - 1,
        "energy_rel_mismatch": float(fr.res.energy_balance()["rel_mismatch"]),
    }


def ratios(start: str, refine: int, extra: tuple = (), variants=tuple(VARIANTS)) -> dict:
    """Dips of the conductors and the ratio of each of ``variants`` for one start and
    mesh (``ratio``: largest dips; ``ratio_5ms``: the dips 5 ms after the load)."""
    need = ("laminated",) + tuple(VARIANTS[v] for v in variants)
    dips = {k: largest_dip(case(start, k, refine, extra)) for k in need}
    lam = dips["laminated"]
    return {
        "dips": dips,
        "ratio": {v: dips[VARIANTS[v]]["dip_V"] / lam["dip_V"] for v in variants},
        "ratio_5ms": {v: dips[VARIANTS[v]]["dip_5ms_V"] / lam["dip_5ms_V"] for v in variants},
    }


def observed(r: list[float]) -> dict:
    """Observed order and Richardson limit of values on meshes ``h, h/2, h/4``.

    Parameters
    ----------
    r : list of float
        Values on the three meshes, coarsest first.

    Returns
    -------
    dict
        ``order`` (``log2`` of the ratio of successive changes; nan if the changes are not
        monotone), ``limit`` (Richardson extrapolation; the finest value if no order) and
        ``change`` (finest minus middle).

    Examples
    --------
    >>> o = observed([1.4, 1.1, 1.025])          # error 0.4 h^2
    >>> round(o["order"], 6), round(o["limit"], 6)
    (2.0, 1.0)
    """
    d1, d2 = r[1] - r[0], r[2] - r[1]
    p = math.log2(d1 / d2) if d1 * d2 > 0 and abs(d2) < abs(d1) else math.nan
    lim = r[2] + d2 / (2**p - 1) if math.isfinite(p) else r[2]
    return {"order": p, "limit": lim, "change": d2}


def table(refines=(0, 1, 2), starts=tuple(STARTS), progress=None) -> dict:
    """The ratio of every start and variant on every mesh, with the observed convergence.

    Parameters
    ----------
    refines : sequence of int
        Mesh levels (three consecutive levels give the observed order).
    starts : sequence of str
        Keys of :data:`STARTS`.
    progress : callable, optional
        Called with ``(start, refine, ratios)`` after each mesh.
    """
    out = {}
    for s in starts:
        per = []
        for k in refines:
            per.append(ratios(s, k))
            if progress:
                progress(s, k, per[-1])
        row = {
            "start": STARTS[s][1],
            "case": f"data/fem/cases/{STARTS[s][0]}",
            "refine": list(refines),
            "meshes": per,
        }
        for v in VARIANTS:
            vals = [p["ratio"][v] for p in per]
            row[v] = {"ratio": vals, **(observed(vals) if len(vals) == 3 else {})}
        out[s] = row
    return out


def markdown(t: dict) -> str:
    """The table of :func:`table` as a markdown table."""
    lines = [
        "| start | variant | ratio on refine "
        + ", ".join(map(str, t[next(iter(t))]["refine"]))
        + " | observed order | extrapolated |",
        "|---|---|---|---|---|",
    ]
    for row in t.values():
        for v in VARIANTS:
            e = row[v]
            lines.append(
                f"| {row['start']} | {v} | "
                + ", ".join(f"{x:.4f}" for x in e["ratio"])
                + f" | {e.get('order', math.nan):.2f} | "
                f"{e.get('limit', math.nan):.3f} |"
            )
    return "\n".join(lines)


#: coil resistance of the curated cases (ohm, Table 5.2)
R_C = 54.5


def source_study(points, refine: int = 1, extra: tuple = (), variants=tuple(VARIANTS)) -> list[dict]:
    """Ratio from contact for pairs ``(i_sb, Z_x)``: stand-by current against source
    impedance (``V_sup = i_sb (R_c + Z_x)``, start ``contact_Zx1100`` otherwise).

    Parameters
    ----------
    points : sequence of (float, float)
        Stand-by currents (A) and source impedances (ohm).
    refine : int
        Mesh level.
    extra : tuple of str
        Further ``--set`` overrides.
    variants : sequence of str
        Keys of :data:`VARIANTS`.

    Returns
    -------
    list of dict
        ``i_sb``, ``Z_x``, ``V_sup`` and the :func:`ratios` entries per point.
    """
    out = []
    for i_sb, Z in points:
        V = i_sb * (R_C + Z)
        r = ratios("contact_Zx1100", refine, (f"circuit.Z_x={Z}", f"circuit.V_sup={V}") + extra, variants)
        out.append({"i_sb": i_sb, "Z_x": Z, "V_sup": V, **r})
    return out
