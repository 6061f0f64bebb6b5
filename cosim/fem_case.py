"""The FEM case file format: scenario sections plus geometry, materials, mesh, solver, static.

``selfsense fem run|static CASE.toml`` read the scenario's ``[run]``, ``[coil]``,
``[circuit]`` and ``[load]`` sections (same keys, same meaning; DESIGN.md) plus:

* ``[geometry]``: dimensions of the half model, m (:class:`fem.geometry.EcoreGeometry`);
  the residual gap is ``coil.x0`` and the fixed armature opening ``geometry.x``.
* ``[materials]``: armature and core lamination and the material models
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
from collections.abc import Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from .errors import InputError
from .scenario import SCENARIO_SPEC, check_table
from .schema import Key, load

__all__ = [
    "FEM_SPEC",
    "load_case",
    "to_fem",
    "build",
    "FemInputs",
    "fem_error",
    "drive",
    "FemRun",
    "simulate",
    "circuit_of",
    "end_turn_L",
]

_G = "half-model dimension"
FEM_SPEC: dict[str, dict[str, Key]] = {
    "meta": dict(SCENARIO_SPEC["meta"]),
    "run": {
        **SCENARIO_SPEC["run"],
        "output_interval": Key(
            "float",
            2.5e-4,
            lo=0,
            lo_open=True,
            unit="s",
            doc="spacing of the rows of results.csv (a whole multiple of solver.step)",
        ),
        "max_steps": Key(
            "int",
            200_000,
            lo=1,
            hi=10**9,
            doc="most FEM time steps a run may take (stop_time / solver.step; each step is "
            "recorded and costs milliseconds to seconds); raise it for a run you mean",
        ),
    },
    "coil": {
        **SCENARIO_SPEC["coil"],
        "x0": Key(
            "float",
            12.6e-6,
            lo=0,
            lo_open=True,
            unit="m",
            doc="residual gap at contact (the FEM needs a finite gap band)",
        ),
        "L_end": Key(
            "float",
            0.0,
            lo=0,
            hi=100.0,
            words=("estimate",),
            unit="H",
            doc="end-turn inductance in series with the coil (2.5-D option; "
            "'estimate': Grover's rectangle, 0.26 mH for the lock)",
        ),
    },
    "circuit": dict(SCENARIO_SPEC["circuit"]),
    "load": dict(SCENARIO_SPEC["load"]),
    "geometry": {
        "w_centre_half": Key("float", 0.008, lo=0, lo_open=True, hi=0.5, unit="m", doc="half centre leg"),
        "w_window": Key("float", 0.014, lo=0, lo_open=True, hi=0.5, unit="m", doc="window width"),
        "w_outer": Key("float", 0.008, lo=0, lo_open=True, hi=0.5, unit="m", doc="outer leg width"),
        "h_window": Key("float", 0.024, lo=0, lo_open=True, hi=0.5, unit="m", doc="leg length"),
        "t_back": Key("float", 0.008, lo=0, lo_open=True, hi=0.5, unit="m", doc="back iron"),
        "coil_clearance": Key("float", 0.001, unit="m", doc="coil to window walls"),
        "armature_thickness": Key(
            "float", 0.0167, lo=1e-4, hi=0.5, unit="m", doc="armature plate thickness (0.1 mm .. 0.5 m)"
        ),
        "armature_overhang": Key("float", 0.0, lo=0, unit="m", doc="beyond the outer leg"),
        "x": Key("float", 0.0, lo=0, unit="m", doc="armature opening (initial, if solver.motion)"),
        "air_margin": Key("float", 0.04, lo=0, lo_open=True, unit="m", doc="air to the A_z = 0 boundary"),
        "depth": Key("float", 0.2, lo=0, lo_open=True, unit="m", doc="out-of-plane length"),
        "density": Key("float", 7870.0, lo=0, lo_open=True, unit="kg/m^3", doc="armature density"),
    },
    "materials": {
        "armature": Key("str", "solid", choices=("laminated", "partial", "solid")),
        "partial_factor": Key(
            "float",
            0.1,
            lo=0,
            hi=1,
            lo_open=True,
            hi_open=True,
            doc="conductivity factor of a partially laminated part (armature and core)",
        ),
        "core": Key(
            "str",
            "laminated",
            choices=("laminated", "partial", "solid"),
            doc="core lamination (thesis Ch. 5 varies core and armature together, "
            "Ch. 6 has a laminated core)",
        ),
        "core_sigma": Key(
            "float",
            7.0e6,
            lo=0,
            hi=6.0e7,
            unit="S/m",
            doc="solid core steel (low-carbon steel, as the armature)",
        ),
        "end_effect": Key(
            "bool",
            False,
            doc="2.5-D option: conductivities times the finite-depth plate "
            "factor of the E's width and the depth (0.811 for the lock)",
        ),
        "core_model": Key("str", "linear", choices=("linear", "bh")),
        "armature_model": Key("str", "linear", choices=("linear", "bh")),
        "core_mu_r": Key("float", 680.0, lo=1, doc="linear core permeability (M940-100A mu_i)"),
        "armature_mu_r": Key("float", 1000.0, lo=1, doc="linear armature permeability"),
        "armature_sigma": Key("float", 7.0e6, lo=0, hi=6.0e7, unit="S/m", doc="solid armature steel"),
        "core_bh": Key("str", "M940-100A", choices=("M940-100A", "1010")),
        "armature_bh": Key("str", "1010", choices=("M940-100A", "1010")),
        "core_bh_file": Key("path", "", doc="CSV H,B (A/m, T) replacing core_bh"),
        "armature_bh_file": Key("path", "", doc="CSV H,B (A/m, T) replacing armature_bh"),
    },
    "mesh": {
        "h_core": Key("float", 1.0e-3, lo=0, lo_open=True, unit="m"),
        "h_air": Key("float", 8.0e-3, lo=0, lo_open=True, unit="m"),
        "h_skin": Key(
            "float", 1.0e-4, lo=0, lo_open=True, unit="m", doc="element size at the armature surfaces"
        ),
        "growth": Key("float", 0.3, lo=0, hi=1, lo_open=True, doc="size growth per element"),
        "n_gap": Key("int", 2, lo=1, hi=64, doc="elements across the gap band"),
        "skin_time": Key(
            "float", 1e-3, lo=0, lo_open=True, unit="s", doc="time scale whose skin depth must be resolved"
        ),
        "per_skin": Key("float", 2.0, lo=0, lo_open=True, doc="elements per skin depth"),
        "refine": Key("int", 0, lo=0, hi=4, doc="halve every size this many times"),
        "max_nodes": Key(
            "int",
            250_000,
            lo=1,
            hi=10**8,
            doc="most mesh nodes a case may make (the default mesh has about 5,300); "
            "raise it for a mesh you mean",
        ),
    },
    "solver": {
        "step": Key(
            "float",
            2.5e-4,
            lo=0,
            lo_open=True,
            unit="s",
            doc="time step (with solver.tolerance: the largest)",
        ),
        "tolerance": Key(
            "float",
            1e-3,
            lo=0,
            hi=0.1,
            doc="error-controlled steps (fixed armature, no activation): local relative error per "
            "step of i and psi (0: fixed steps of solver.step, solver.scheme)",
        ),
        "scheme": Key("str", "bdf2", choices=("bdf2", "euler")),
        "snapshot_interval": Key("float", 0.0, lo=0, unit="s", doc="field snapshots (0: stop_time / 10)"),
        "t_activate": Key(
            "float",
            -1.0,
            unit="s",
            doc="start circuit.activation (direct, capacitor, inductor) at this "
            "time (< 0: never); no restoration",
        ),
        "motion": Key("bool", False, doc="move the armature under [load] and f_m (B-H: Newton per step)"),
        "hold_until": Key(
            "float", 0.0, lo=0, unit="s", doc="armature held at geometry.x until this time (a spacer)"
        ),
        "coupling_passes": Key(
            "int", 2, lo=1, hi=10, doc="mechanics-field passes per step (2: predictor-corrector)"
        ),
    },
    "static": {
        "openings": Key(
            "floats",
            [0.0, 5e-6, 1e-5, 2e-5, 5e-5, 1e-4, 2e-4, 5e-4, 1e-3, 2e-3],
            lo=0,
            unit="m",
            doc="armature openings x of the tables",
        ),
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
        raise InputError(
            where, "solver.step", s["step"], f"a divisor of run.stop_time = {r['stop_time']} (s)"
        )
    if n > r["max_steps"]:
        raise InputError(
            where,
            "run.stop_time",
            r["stop_time"],
            f"a run of at most run.max_steps = {r['max_steps']} steps (this one takes {n:.3g} of "
            f"solver.step = {s['step']:g} s): a shorter run, a larger solver.step, or raise run.max_steps",
        )
    m = r["output_interval"] / s["step"]
    if m < 1 - 1e-9 or abs(m - round(m)) > 1e-6 * m:
        raise InputError(
            where,
            "run.output_interval",
            r["output_interval"],
            f"a whole multiple of solver.step = {s['step']} (s)",
        )
    _check_lumped_only(case, where)
    sup = case["circuit"]["suppression"]
    if sup != "none":
        if s["t_activate"] >= 0 and case["circuit"]["activation"] in ("capacitor", "inductor"):
            raise InputError(
                where,
                "circuit.suppression",
                sup,
                "'none' with capacitor or inductor activation (not supported)",
            )
        for k in ("core_model", "armature_model"):
            if case["materials"][k] != "linear":
                raise InputError(
                    where, "circuit.suppression", sup, f"'none' with materials.{k} = 'bh' (not supported)"
                )
    if s["t_activate"] >= 0 and case["circuit"]["activation"] in ("capacitor", "inductor"):
        for k in ("core_model", "armature_model"):
            if case["materials"][k] != "linear":
                raise InputError(
                    where,
                    f"materials.{k}",
                    case["materials"][k],
                    f"'linear' with circuit.activation = {case['circuit']['activation']!r}",
                )
    L_end = case["coil"]["L_end"]
    if L_end != 0.0:
        bh = "bh" in (case["materials"]["core_model"], case["materials"]["armature_model"])
        act = s["t_activate"] >= 0 and case["circuit"]["activation"] in ("capacitor", "inductor")
        if (bh and s["motion"]) or act:
            raise InputError(
                where,
                "coil.L_end",
                L_end,
                "0 with moving B-H materials or capacitor/inductor activation (not supported)",
            )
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
    import re

    key = getattr(exc, "key", None) or "?"
    sec = (section_of or {}).get(key, "")
    name = f"{sec}.{key}" if sec else key
    # the library's "geometry.x = v: must be > 0" reads "x = v is not allowed: expected > 0"
    allowed = re.sub(r"^(must be|expected) ", "", re.sub(r"^[\w.]+ = [^:\s]*: ", "", str(exc)))
    return InputError(where, name, getattr(exc, "value", None), allowed)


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
    owners = (
        {k: "geometry" for k in gsec}
        | {"x0": "coil"}
        | {k: "mesh" for k in mesh}
        | {k: "materials" for k in msec}
        | {"bh": "materials"}
    )
    try:
        geom = EcoreGeometry(x0=case["coil"]["x0"], **gsec)
        from fem.end_effects import plate_end_factor

        end = plate_end_factor(2 * geom.x_outer, geom.depth) if msec["end_effect"] else 1.0
        ms = MaterialSpec(
            **{f.name: msec[f.name] for f in fields(MaterialSpec) if f.name != "end_factor"}, end_factor=end
        )
        spec = MeshSpec(
            **{k: mesh[k] for k in ("h_core", "h_air", "h_skin", "growth", "n_gap", "skin_time", "per_skin")}
        ).refined(mesh["refine"])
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
        raise InputError(
            where, "coil.A_eq", A_eq, f"the geometry's A_eq = {geom.A_eq:.6g} m^2 (eq. 5.7) within 1 %"
        )
    return FemInputs(geom, ms, spec, case["coil"]["N"], core, arm)


def build(case: dict):
    """Mesh and assemble the case's problem (mesh errors -> :class:`InputError`)."""
    from fem.assembly import make_problem
    from fem.build import mesh_for
    from fem.errors import FemError

    fi = to_fem(case)
    try:
        tm = mesh_for(fi.geometry, fi.mesh, fi.core, fi.armature)
    except FemError as exc:
        raise fem_error(exc, case.get("_file", "case"), {k: "mesh" for k in FEM_SPEC["mesh"]}) from None
    n_nodes, limit = tm.mesh.p.shape[1], case["mesh"]["max_nodes"]
    if n_nodes > limit:
        raise InputError(
            case.get("_file", "case"),
            "mesh.max_nodes",
            limit,
            f"a mesh of at most mesh.max_nodes nodes (this case makes {n_nodes}: smaller geometry, "
            f"larger mesh sizes, a lower mesh.refine, or raise mesh.max_nodes)",
        )
    return fi, make_problem(tm, fi.N, fi.core, fi.armature)


def end_turn_L(case: dict, fi) -> float:
    """``coil.L_end`` (H): the number, or Grover's estimate for ``"estimate"``."""
    from fem.end_effects import end_turn_inductance

    v = case["coil"]["L_end"]
    return end_turn_inductance(fi.geometry, case["coil"]["N"]) if v == "estimate" else float(v)


#: keys of the lumped engines (the real high-voltage source, relay, armature mount) the
#: FEM does not model: a case must leave them at their defaults
LUMPED_ONLY = (
    ("circuit", "P_in_max", 0.0),
    ("circuit", "eta_up", 1.0),
    ("circuit", "R_up", 0.0),
    ("circuit", "C_up", 0.0),
    ("circuit", "t_relay", 0.0),
    ("load", "mount_k", 0.0),
)


def _check_lumped_only(case: dict, where: str) -> None:
    """Refuse a key only ``selfsense run`` and ``reference`` model (exit 2)."""
    for sec, key, default in LUMPED_ONLY:
        value = case.get(sec, {}).get(key, default)
        if value != default:
            raise InputError(
                where,
                f"{sec}.{key}",
                value,
                f"{default!r} in a FEM case (modelled by selfsense run and reference only)",
            )


def circuit_of(case: dict):
    """The :class:`fem.activation.Circuit` of the case's ``[circuit]`` (same keys as the
    lumped model) with ``solver.t_activate``."""
    from fem.activation import Circuit

    c = case["circuit"]
    return Circuit(
        t_activate=case["solver"]["t_activate"],
        **{
            k: c[k]
            for k in (
                "V_sup",
                "Z_x",
                "activation",
                "V_up",
                "R_on",
                "C",
                "V_C0",
                "L_s",
                "i_2",
                "R_s",
                "junction",
            )
        },
    )


def drive(case: dict):
    """Thevenin drive ``(V_th(t), R_th(t))`` of the case: stand-by ``V_sup`` through
    ``Z_x``, switched to ``V_up`` through ``R_on`` after ``solver.t_activate`` (direct
    high-voltage activation)."""
    c, s = case["circuit"], case["solver"]
    t_act, V_sup, Z_x = s["t_activate"], c["V_sup"], c["Z_x"]
    if t_act < 0 or c["activation"] == "none":
        return (lambda t: V_sup), (lambda t: Z_x)
    V_up, R_on = c["V_up"], c["R_on"]
    return (lambda t: V_up if t > t_act + 1e-12 else V_sup), (lambda t: R_on if t > t_act + 1e-12 else Z_x)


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

    from fem.statics import solve_static

    if P is None:
        fi, P = build(case)
    else:
        fi = to_fem(case)
    coil, r = case["coil"], case["run"]
    i_sb = case["circuit"]["V_sup"] / (coil["R_c"] + case["circuit"]["Z_x"])
    L0 = solve_static(P, i_sb).L
    t0 = _time.perf_counter()
    res = _integrate(case, fi, P, progress)
    wall = _time.perf_counter() - t0
    k = np.arange(0, res.time.size, int(round(r["output_interval"] / case["solver"]["step"])))
    return FemRun(fi, P, res, res.time[k], _output_table(case, fi, res.columns, k), L0, wall)


def _integrate(case: dict, fi, P, progress):
    """The case's time loop: activation of a capacitor or inductor on the fixed armature,
    the moving solver (motion, with any activation, or a suppression element), or the
    fixed armature; its result."""
    from fem.transient import run_transient

    from .lock_params import load_params
    from .lumped.loads import load_function

    r, s, coil = case["run"], case["solver"], case["coil"]
    h = s["step"]
    n = int(round(r["stop_time"] / h))
    snap = s["snapshot_interval"] or r["stop_time"] / 10
    common = dict(scheme=s["scheme"], initial=r["initial"], snapshot_every=max(1, int(round(snap / h))))
    common["progress"] = progress
    act = s["t_activate"] >= 0 and case["circuit"]["activation"] in ("capacitor", "inductor")
    if act and not s["motion"]:
        from fem.activation import run_activation

        return run_activation(P, coil["R_c"], circuit_of(case), h, n, **common)
    if act:  # the moving armature with the circuit's own drive
        common["circuit"] = circuit_of(case)
    V_th, R_th = drive(case)
    L_end = {} if coil["L_end"] == 0.0 else {"L_end": end_turn_L(case, fi)}
    if s["motion"] or case["circuit"]["suppression"] != "none":
        from fem.dynamics import run_moving

        c = case["circuit"]
        clamp = {"none": None, "diode": c["V_f"], "clamp": c["V_clamp"]}[c["suppression"]]
        # a fixed armature with suppression: the moving solver, held for the whole run
        hold = s["hold_until"] if s["motion"] else 2 * r["stop_time"]
        force = load_function(load_params(case["load"]))[0]
        return run_moving(
            P,
            V_th,
            coil["R_c"],
            R_th,
            force,
            coil["m"],
            h,
            n,
            coupling_passes=s["coupling_passes"],
            hold_until=hold,
            clamp=clamp,
            **common,
            **L_end,
        )
    # error control without a switching source (a jump of V_th breaks the step's
    # history; a switched drive keeps the fixed steps)
    tol = (s["tolerance"] or None) if s["t_activate"] < 0 else None
    return run_transient(P, V_th, coil["R_c"], R_th, h, n, tol=tol, **common, **L_end)


def _output_table(case: dict, fi, cols: dict, k) -> dict:
    """The ``results.csv`` columns at the output rows ``k`` (SI units): the loop's
    quantities, a held armature's ``x`` and ``v``, and the eddy quantities."""
    import numpy as np

    from fem.extraction import eddy_quantities

    g, coil = fi.geometry, case["coil"]
    moving = "x" in cols
    table = {q: cols[q][k] for q in ("i", "V_sens", "psi", "phi")}
    table["x"] = cols["x"][k] if moving else np.full(k.size, g.x)
    table["v"] = cols["v"][k] if moving else np.zeros(k.size)
    table.update({q: cols[q][k] for q in ("f_m", "P_eddy", "W_mag", "P_ohm")})
    if moving:
        table.update(F_ex=cols["F_ex"][k], P_mech=cols["P_mech"][k])
    if "v_C" in cols:
        table.update(v_C=cols["v_C"][k], P_supply=cols["P_supply"][k])
    if "P_supp" in cols and case["circuit"]["suppression"] != "none":
        table.update(P_supp=cols["P_supp"][k], P_supply=cols["P_supply"][k])
    mu_a = fi.materials.armature_mu_r if fi.materials.armature_model == "linear" else fi.armature.mu_r_initial
    path = g.armature_path / mu_a
    table.update(
        eddy_quantities(table["i"], table["phi"], table["x"], coil["N"], coil["A_eq"], coil["l"], g.x0, path)
    )
    return table
