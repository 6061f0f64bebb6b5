"""The FEM case file format: scenario sections plus geometry, materials, mesh, solver, static.

``selfsense fem run|static CASE.toml`` read the scenario's ``[run]``, ``[coil]``,
``[circuit]`` and ``[load]`` sections (same keys, same meaning; DESIGN.md) plus:

* ``[geometry]``: dimensions of the half model, m (:class:`fem.geometry.EcoreGeometry`);
  the residual gap is ``coil.x0`` and the fixed armature opening ``geometry.x``.
* ``[materials]``: armature lamination and the material models
  (:class:`fem.build.MaterialSpec`), optional B-H files (CSV ``H,B`` in A/m, T).
* ``[mesh]``: element sizes and grading (:class:`fem.mesh.MeshSpec`), ``refine`` levels.
* ``[solver]``: time step, scheme, field snapshots, activation time.
* ``[static]``: openings and currents of the ``fem static`` tables.

:func:`to_fem` turns a checked case into the plain values the :mod:`fem` library takes;
library errors (:class:`fem.errors.FemError`) become :class:`~cosim.errors.InputError`
naming the file and key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Sequence

from .errors import InputError
from .scenario import SCENARIO_SPEC, check_table
from .schema import Key, load

__all__ = ["FEM_SPEC", "load_case", "to_fem", "build", "FemInputs", "fem_error", "drive",
           "FemRun", "simulate"]

_G = "half-model dimension"
FEM_SPEC: dict[str, dict[str, Key]] = {
    "meta": dict(SCENARIO_SPEC["meta"]),
    "run": dict(SCENARIO_SPEC["run"]),
    "coil": {**SCENARIO_SPEC["coil"],
             "x0": Key("float", 12.6e-6, lo=0, lo_open=True, unit="m",
                       doc="residual gap at contact (the FEM needs a finite gap band)")},
    "circuit": dict(SCENARIO_SPEC["circuit"]),
    "load": dict(SCENARIO_SPEC["load"]),
    "geometry": {
        "w_centre_half": Key("float", 0.008, lo=0, lo_open=True, unit="m", doc="half centre leg"),
        "w_window": Key("float", 0.014, lo=0, lo_open=True, unit="m", doc="window width"),
        "w_outer": Key("float", 0.008, lo=0, lo_open=True, unit="m", doc="outer leg width"),
        "h_window": Key("float", 0.024, lo=0, lo_open=True, unit="m", doc="leg length"),
        "t_back": Key("float", 0.008, lo=0, lo_open=True, unit="m", doc="back iron"),
        "coil_clearance": Key("float", 0.001, unit="m", doc="coil to window walls"),
        "armature_thickness": Key("float", 0.0167, lo=0, lo_open=True, unit="m"),
        "armature_overhang": Key("float", 0.0, lo=0, unit="m", doc="beyond the outer leg"),
        "x": Key("float", 0.0, lo=0, unit="m", doc="fixed armature opening (this issue)"),
        "air_margin": Key("float", 0.04, lo=0, lo_open=True, unit="m",
                          doc="air to the A_z = 0 boundary"),
        "depth": Key("float", 0.2, lo=0, lo_open=True, unit="m", doc="out-of-plane length"),
        "density": Key("float", 7870.0, lo=0, lo_open=True, unit="kg/m^3",
                       doc="armature density"),
    },
    "materials": {
        "armature": Key("str", "solid", choices=("laminated", "partial", "solid")),
        "partial_factor": Key("float", 0.1, lo=0, hi=1, lo_open=True, hi_open=True,
                              doc="conductivity factor of a partially laminated armature"),
        "core_model": Key("str", "linear", choices=("linear", "bh")),
        "armature_model": Key("str", "linear", choices=("linear", "bh")),
        "core_mu_r": Key("float", 680.0, lo=1, doc="linear core permeability (M940-100A mu_i)"),
        "armature_mu_r": Key("float", 1000.0, lo=1, doc="linear armature permeability"),
        "armature_sigma": Key("float", 7.0e6, lo=0, unit="S/m", doc="solid armature steel"),
        "core_bh": Key("str", "M940-100A", choices=("M940-100A", "1010")),
        "armature_bh": Key("str", "1010", choices=("M940-100A", "1010")),
        "core_bh_file": Key("path", "", doc="CSV H,B (A/m, T) replacing core_bh"),
        "armature_bh_file": Key("path", "", doc="CSV H,B (A/m, T) replacing armature_bh"),
    },
    "mesh": {
        "h_core": Key("float", 1.0e-3, lo=0, lo_open=True, unit="m"),
        "h_air": Key("float", 8.0e-3, lo=0, lo_open=True, unit="m"),
        "h_skin": Key("float", 1.0e-4, lo=0, lo_open=True, unit="m",
                      doc="element size at the armature surfaces"),
        "growth": Key("float", 0.3, lo=0, hi=1, lo_open=True, doc="size growth per element"),
        "n_gap": Key("int", 2, lo=1, hi=64, doc="elements across the gap band"),
        "skin_time": Key("float", 1e-3, lo=0, lo_open=True, unit="s",
                         doc="time scale whose skin depth must be resolved"),
        "per_skin": Key("float", 2.0, lo=0, lo_open=True, doc="elements per skin depth"),
        "refine": Key("int", 0, lo=0, hi=4, doc="halve every size this many times"),
    },
    "solver": {
        "step": Key("float", 2.5e-4, lo=0, lo_open=True, unit="s", doc="time step"),
        "scheme": Key("str", "bdf2", choices=("bdf2", "euler")),
        "snapshot_interval": Key("float", 0.0, lo=0, unit="s",
                                 doc="field snapshots (0: stop_time / 10)"),
        "t_activate": Key("float", -1.0, unit="s",
                          doc="switch to circuit.V_up through R_on at this time (< 0: never)"),
        "motion": Key("bool", False,
                      doc="move the armature under [load] and f_m (linear materials only)"),
        "hold_until": Key("float", 0.0, lo=0, unit="s",
                          doc="armature held at geometry.x until this time (a spacer)"),
        "coupling_passes": Key("int", 2, lo=1, hi=10,
                               doc="mechanics-field passes per step (2: predictor-corrector)"),
    },
    "static": {
        "openings": Key("floats", [0.0, 5e-6, 1e-5, 2e-5, 5e-5, 1e-4, 2e-4, 5e-4, 1e-3, 2e-3],
                        lo=0, unit="m", doc="armature openings x of the tables"),
        "currents": Key("floats", [0.0216, 0.05, 0.1, 0.22], lo=0, lo_open=True, unit="A"),
        "virtual_work": Key("bool", True, doc="cross-check the eggshell force by virtual work"),
    },
}


def load_case(path: str | Path, overrides: Sequence[str] = ()) -> dict[str, dict[str, Any]]:
    """Read and check a FEM case file (with ``--set`` overrides)."""
    case = load(path, FEM_SPEC, overrides)
    s, r = case["solver"], case["run"]
    where = str(path)
    n = r["stop_time"] / s["step"]
    if abs(n - round(n)) > 1e-6 * n:
        raise InputError(where, "solver.step", s["step"],
                         f"a divisor of run.stop_time = {r['stop_time']} (s)")
    m = r["output_interval"] / s["step"]
    if m < 1 - 1e-9 or abs(m - round(m)) > 1e-6 * m:
        raise InputError(where, "run.output_interval", r["output_interval"],
                         f"a whole multiple of solver.step = {s['step']} (s)")
    if s["t_activate"] >= 0 and case["circuit"]["activation"] not in ("direct", "none"):
        raise InputError(where, "circuit.activation", case["circuit"]["activation"],
                         "'direct' or 'none' in selfsense fem run with a fixed armature")
    if s["motion"]:
        for k in ("core_model", "armature_model"):
            if case["materials"][k] != "linear":
                raise InputError(where, f"materials.{k}", case["materials"][k],
                                 "'linear' when solver.motion = true (moving B-H: not yet)")
    if case["load"]["kind"] == "table":
        check_table(case["load"]["file"], where)
    case["_file"] = where
    return case


@dataclass
class FemInputs:
    """Plain values for the :mod:`fem` library."""

    geometry: Any
    materials: Any
    mesh: Any
    N: float
    core: Any = None
    armature: Any = None


def _read_bh(path: str, where: str, key: str):
    import numpy as np

    try:
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except (OSError, ValueError) as exc:
        raise InputError(where, key, path, f"a CSV file with header H,B ({exc})") from None
    return tuple(data[:, 1]), tuple(data[:, 0])


def fem_error(exc, where: str, section_of: dict | None = None) -> InputError:
    """Turn a :class:`fem.errors.FemError` into an InputError naming the case key."""
    key = getattr(exc, "key", None) or "?"
    sec = (section_of or {}).get(key, "")
    name = f"{sec}.{key}" if sec else key
    return InputError(where, name, getattr(exc, "value", None), str(exc))


def to_fem(case: dict) -> FemInputs:
    """Build geometry, material and mesh specs from a checked case (library errors ->
    :class:`InputError`)."""
    from fem.build import MaterialSpec, armature_material, core_material
    from fem.errors import FemError
    from fem.geometry import EcoreGeometry
    from fem.materials import BHMaterial
    from fem.mesh import MeshSpec

    where = case.get("_file", "case")
    gsec, msec, mesh = case["geometry"], case["materials"], case["mesh"]
    owners = {k: "geometry" for k in gsec} | {"x0": "coil"} | {k: "mesh" for k in mesh} \
        | {k: "materials" for k in msec} | {"bh": "materials"}
    try:
        geom = EcoreGeometry(x0=case["coil"]["x0"], **gsec)
        ms = MaterialSpec(**{f.name: msec[f.name] for f in fields(MaterialSpec)})
        spec = MeshSpec(**{k: mesh[k] for k in ("h_core", "h_air", "h_skin", "growth", "n_gap",
                                                "skin_time", "per_skin")}).refined(mesh["refine"])
        core, arm = core_material(ms), armature_material(ms)
        if msec["core_bh_file"] and ms.core_model == "bh":
            B, H = _read_bh(msec["core_bh_file"], where, "materials.core_bh_file")
            core = BHMaterial(Path(msec["core_bh_file"]).name, B, H, core.sigma)
        if msec["armature_bh_file"] and ms.armature_model == "bh":
            B, H = _read_bh(msec["armature_bh_file"], where, "materials.armature_bh_file")
            arm = BHMaterial(Path(msec["armature_bh_file"]).name, B, H, arm.sigma)
    except FemError as exc:
        raise fem_error(exc, where, owners) from None
    A_eq = case["coil"]["A_eq"]
    if not math.isclose(A_eq, geom.A_eq, rel_tol=0.01):
        raise InputError(where, "coil.A_eq", A_eq,
                         f"the geometry's A_eq = {geom.A_eq:.6g} m^2 (eq. 5.7) within 1 %")
    return FemInputs(geom, ms, spec, case["coil"]["N"], core, arm)


def build(case: dict):
    """Mesh and assemble the case's problem (mesh errors -> :class:`InputError`)."""
    from fem.assembly import make_problem
    from fem.errors import FemError
    from fem.mesh import build_mesh, skin_depth

    fi = to_fem(case)
    mu = fi.materials.armature_mu_r if fi.materials.armature_model == "linear" \
        else fi.armature.mu_r_initial
    try:
        tm = build_mesh(fi.geometry, fi.mesh, skin_depth(mu, fi.armature.sigma,
                                                         fi.mesh.skin_time))
    except FemError as exc:
        raise fem_error(exc, case.get("_file", "case"),
                        {k: "mesh" for k in FEM_SPEC["mesh"]}) from None
    return fi, make_problem(tm, fi.N, fi.core, fi.armature)


def drive(case: dict):
    """Thevenin drive ``(V_th(t), R_th(t))`` of the case: stand-by ``V_sup`` through
    ``Z_x``, switched to ``V_up`` through ``R_on`` after ``solver.t_activate`` (direct
    high-voltage activation)."""
    c, s = case["circuit"], case["solver"]
    t_act, V_sup, Z_x = s["t_activate"], c["V_sup"], c["Z_x"]
    if t_act < 0 or c["activation"] == "none":
        return (lambda t: V_sup), (lambda t: Z_x)
    V_up, R_on = c["V_up"], c["R_on"]
    return (lambda t: V_up if t > t_act + 1e-12 else V_sup), \
        (lambda t: R_on if t > t_act + 1e-12 else Z_x)


@dataclass
class FemRun:
    """A computed ``fem run``: the inputs, the problem, the full-rate result, the
    output-rate ``table`` (results.csv columns incl. the eddy variables of eqs
    5.36-5.45) at ``time``, the static stand-by inductance ``L0`` (H) and the wall
    time of the stepping (s)."""

    fi: Any
    P: Any
    res: Any
    time: Any
    table: dict
    L0: float
    wall: float

    @property
    def interrupted(self) -> bool:
        return bool(self.res.interrupted)


def simulate(case: dict, progress=None, P=None) -> FemRun:
    """Run the case's transient (armature moving if ``solver.motion``).

    ``progress(frac)`` is called after every step; a ``KeyboardInterrupt`` ends the run
    early with the steps done so far (``FemRun.interrupted``). ``P`` reuses an already
    built problem of the same case.
    """
    import time as _time

    import numpy as np
    from fem.extraction import eddy_quantities
    from fem.statics import solve_static
    from fem.transient import run_transient

    from .lock_params import load_params
    from .lumped.loads import load_function

    if P is None:
        fi, P = build(case)
    else:
        fi = to_fem(case)
    r, s, coil = case["run"], case["solver"], case["coil"]
    h = s["step"]
    n = int(round(r["stop_time"] / h))
    every = int(round(r["output_interval"] / h))
    snap = s["snapshot_interval"] or r["stop_time"] / 10
    every_snap = max(1, int(round(snap / h)))
    V_th, R_th = drive(case)
    i_sb = case["circuit"]["V_sup"] / (coil["R_c"] + case["circuit"]["Z_x"])
    L0 = solve_static(P, i_sb).L
    t0 = _time.perf_counter()
    if s["motion"]:
        from fem.dynamics import run_moving

        res = run_moving(P, V_th, coil["R_c"], R_th, load_function(load_params(case["load"]))[0], coil["m"],
                         h, n, scheme=s["scheme"], initial=r["initial"],
                         coupling_passes=s["coupling_passes"], snapshot_every=every_snap,
                         hold_until=s["hold_until"], progress=progress)
    else:
        res = run_transient(P, V_th, coil["R_c"], R_th, h, n, scheme=s["scheme"],
                            initial=r["initial"], snapshot_every=every_snap, progress=progress)
    wall = _time.perf_counter() - t0
    cols = res.columns
    k = np.arange(0, res.time.size, every)
    g = fi.geometry
    moving = "x" in cols
    table = {"i": cols["i"][k], "V_sens": cols["V_sens"][k], "psi": cols["psi"][k],
             "phi": cols["phi"][k],
             "x": cols["x"][k] if moving else np.full(k.size, g.x),
             "v": cols["v"][k] if moving else np.zeros(k.size),
             "f_m": cols["f_m"][k], "P_eddy": cols["P_eddy"][k], "W_mag": cols["W_mag"][k],
             "P_ohm": cols["P_ohm"][k]}
    if moving:
        table.update(F_ex=cols["F_ex"][k], P_mech=cols["P_mech"][k])
    mu_a = fi.materials.armature_mu_r if fi.materials.armature_model == "linear" \
        else fi.armature.mu_r_initial
    table.update(eddy_quantities(table["i"], table["phi"], table["x"], coil["N"], coil["A_eq"],
                                 coil["l"], g.x0, g.armature_path / mu_a))
    return FemRun(fi, P, res, res.time[k], table, L0, wall)
