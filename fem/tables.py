"""Static tables of the lock: flux linkage psi(x, i), co-energy W'(x, i) and force f_m(x, i).

The lumped table coil takes its magnetic law from these arrays: one
magnetostatic solve per (opening ``x``, current ``i``) on a mesh of that opening, with
the materials of the case (B-H curves included), Newton warm-started along the current
axis. The conductivity of the armature does not enter magnetostatics, so the laminated,
partial and solid armatures share one table for a given core/armature B-H pair.

Per point the table holds the FEM's flux linkage ``psi`` (Wb), the coil's linkage of the
armature flux ``psi_a = N phi_a`` (Wb; ``phi_a`` the flux along the armature at the
window's mid-line, :func:`fem.statics.armature_flux_linkage`; the leakage linkage is
``psi - psi_a``), its co-energy
``W_co = i psi - W`` (J; ``W = int w(B) dV``, exact for a nonlinear material) and the
eggshell (Maxwell-stress) force ``f_m`` (N, > 0 attraction). :func:`coenergy_force`
gives the force a lumped model derives from the same table, ``f_m = -dW'/dx`` at fixed
``i``, to check it against the stress force.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .assembly import make_problem
from .mesh import MeshSpec, build_mesh
from .statics import solve_static

__all__ = [
    "StaticTables",
    "static_tables",
    "coenergy_force",
    "coenergy_integral",
    "graded_openings",
    "graded_currents",
    "write_tables",
    "read_tables",
    "COLUMNS",
    "COLUMNS_V1",
]

#: Columns of the long-format CSV, one row per (x, i).
COLUMNS = ("x", "i", "psi", "psi_a", "W_co", "f_m", "newton_iterations")

#: The columns of a table written before ``psi_a`` (still readable).
COLUMNS_V1 = ("x", "i", "psi", "W_co", "f_m", "newton_iterations")


def graded_openings(x_max: float = 1.0e-2) -> np.ndarray:
    """Openings (m) from contact (0) to ``x_max``, graded roughly geometrically.

    The flux linkage changes fastest near contact (gap ``x0`` of ~10 um), so the points
    crowd there: 0, 5, 10, 20, 35, 50, 75, 100, 150, 200, 300, 450, 650 um, 1 mm, then
    1.5, 2.2, 3.3, 5, 7.5 mm and ``x_max`` (points beyond ``x_max`` are dropped).

    Parameters
    ----------
    x_max : float
        Largest opening (m), > 0.
    """
    base = np.array(
        [
            0.0,
            5e-6,
            1e-5,
            2e-5,
            3.5e-5,
            5e-5,
            7.5e-5,
            1e-4,
            1.5e-4,
            2e-4,
            3e-4,
            4.5e-4,
            6.5e-4,
            1e-3,
            1.5e-3,
            2.2e-3,
            3.3e-3,
            5e-3,
            7.5e-3,
        ]
    )
    return np.append(base[base < x_max * (1 - 1e-9)], x_max)


def graded_currents(i_max: float) -> np.ndarray:
    """Currents (A) from 0 to ``i_max``, dense where the iron starts to saturate.

    Fractions of ``i_max``: 0, 0.25, 0.5, 1, 2, 3.5, 5, 7.5, 10, 15, 20, 30, 40, 55, 70,
    85, 100 %.

    Parameters
    ----------
    i_max : float
        Largest current (A), > 0 (e.g. ``1.05 V_up / R_c``).
    """
    frac = np.array(
        [0.0, 0.0025, 0.005, 0.01, 0.02, 0.035, 0.05, 0.075, 0.1, 0.15, 0.2, 0.3, 0.4, 0.55, 0.7, 0.85, 1.0]
    )
    return i_max * frac


@dataclass
class StaticTables:
    """Static tables on the grid ``x`` x ``i`` (arrays of shape ``(x.size, i.size)``).

    Attributes
    ----------
    x : ndarray
        Openings (m), increasing, ``x[0] = 0`` is contact (gap ``x0``).
    i : ndarray
        Currents (A), increasing, ``i[0] = 0``.
    psi : ndarray
        Flux linkage (Wb).
    psi_a : ndarray
        Armature flux linkage ``N phi_a`` (Wb); NaN in a table read from a file without
        the column.
    W_co : ndarray
        Co-energy ``i psi - W`` (J).
    f_m : ndarray
        Eggshell force (N, > 0 attraction).
    newton_iterations : ndarray
        Newton iterations of each solve (0 for linear materials and ``i = 0``).
    meta : dict
        Provenance (materials, mesh, DOFs, timings); written beside the CSV.
    """

    x: np.ndarray
    i: np.ndarray
    psi: np.ndarray
    psi_a: np.ndarray
    W_co: np.ndarray
    f_m: np.ndarray
    newton_iterations: np.ndarray
    meta: dict

    def rows(self) -> np.ndarray:
        """Long format ``(x.size * i.size, 7)`` with the :data:`COLUMNS`, x slowest."""
        X, I = np.meshgrid(self.x, self.i, indexing="ij")
        cols = (X, I, self.psi, self.psi_a, self.W_co, self.f_m, self.newton_iterations)
        return np.column_stack([a.ravel() for a in cols])


def static_tables(
    geom, N: float, core, armature, openings, currents, spec: MeshSpec = MeshSpec(), progress=None
) -> StaticTables:
    """Solve the magnetostatics on every (opening, current) of the grid.

    Parameters
    ----------
    geom : fem.geometry.EcoreGeometry
        Geometry; its ``x`` is replaced by each opening.
    N : float
        Coil turns.
    core, armature : material
        Materials (:mod:`fem.materials`); their conductivities are not used.
    openings : array_like
        Openings ``x`` (m), strictly increasing, ``>= 0``.
    currents : array_like
        Currents (A), strictly increasing, starting at 0.
    spec : MeshSpec
        Mesh sizes (one mesh per opening, same sizes).
    progress : callable, optional
        ``progress(fraction)`` after every opening.

    Returns
    -------
    StaticTables
    """
    import time

    x, cur = np.asarray(openings, float), np.asarray(currents, float)
    if x.size < 2 or np.any(np.diff(x) <= 0) or x[0] < 0:
        raise ValueError("openings must increase strictly from >= 0")
    if cur.size < 2 or np.any(np.diff(cur) <= 0) or cur[0] != 0:
        raise ValueError("currents must increase strictly from 0")
    shape = (x.size, cur.size)
    psi, psi_a, wco, f = np.zeros(shape), np.zeros(shape), np.zeros(shape), np.zeros(shape)
    nit = np.zeros(shape, int)
    t0, ndof = time.perf_counter(), 0
    for j, xj in enumerate(x):
        P = make_problem(build_mesh(replace(geom, x=float(xj)), spec), N, core, armature)
        ndof = max(ndof, P.ndof)
        A = None
        for k in range(1, cur.size):
            r = solve_static(P, float(cur[k]), A0=A)
            A = r.A
            psi[j, k], psi_a[j, k], wco[j, k] = r.psi, r.psi_a, r.W_co
            f[j, k], nit[j, k] = r.f_egg, r.newton_iterations
        if progress is not None:
            progress((j + 1) / x.size)
    meta = {
        "N": float(N),
        "x0_m": float(geom.x0),
        "core": getattr(core, "name", str(core)),
        "armature": getattr(armature, "name", str(armature)),
        "nonlinear": not (getattr(core, "linear", True) and getattr(armature, "linear", True)),
        "mesh": {k: getattr(spec, k) for k in ("h_core", "h_air", "h_skin", "growth", "n_gap")},
        "ndof_max": int(ndof),
        "solves": int(x.size * (cur.size - 1)),
        "wall_time_s": time.perf_counter() - t0,
    }
    return StaticTables(x, cur, psi, psi_a, wco, f, nit, meta)


def coenergy_integral(tab: StaticTables) -> np.ndarray:
    """Co-energy ``int_0^i psi di'`` (J) of every table point from the psi column alone.

    Monotone cubic (PCHIP) in ``i`` at each opening, integrated exactly: the co-energy
    a lumped model built on the psi table sees. Against the FEM's own ``W_co`` it
    measures how well the current grid resolves psi(i).

    Parameters
    ----------
    tab : StaticTables
    """
    from scipy.interpolate import PchipInterpolator

    out = np.zeros_like(tab.psi)
    for j in range(tab.x.size):
        anti = PchipInterpolator(tab.i, tab.psi[j]).antiderivative()
        out[j] = anti(tab.i) - anti(tab.i[0])
    return out


def coenergy_force(tab: StaticTables, W=None) -> np.ndarray:
    """Force ``-dW'/dx`` at fixed current (N) at every table point.

    ``W'`` (default: the FEM's ``W_co``) is interpolated along ``x`` by a cubic spline in
    ``u = ln(x + x0)``, over which the co-energy is smooth (it goes like ``1/(l + x0 + x)``
    for small openings, like ``ln`` of the opening for large ones), and differentiated.

    Parameters
    ----------
    tab : StaticTables
    W : ndarray, optional
        Co-energy table (J) to differentiate instead of ``tab.W_co``.
    """
    from scipy.interpolate import CubicSpline

    W = tab.W_co if W is None else W
    x0 = tab.meta["x0_m"]
    u = np.log(tab.x + x0)
    spl = CubicSpline(u, W, axis=0)
    return -spl(u, 1) / (tab.x + x0)[:, None]


def write_tables(tab: StaticTables, path: str | Path, extra_meta: dict | None = None) -> Path:
    """Write ``path`` (CSV, :data:`COLUMNS`) and its provenance ``path.with_suffix('.json')``.

    Parameters
    ----------
    tab : StaticTables
    path : str or Path
        CSV file to write.
    extra_meta : dict, optional
        More provenance (case file, command line, checks).

    Returns
    -------
    Path
        The JSON provenance file.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savetxt(
        path, tab.rows(), delimiter=",", header=",".join(COLUMNS), comments="", fmt=["%.10g"] * 6 + ["%d"]
    )
    meta = dict(
        tab.meta,
        **(extra_meta or {}),
        nx=int(tab.x.size),
        ni=int(tab.i.size),
        columns={
            "x": "m",
            "i": "A",
            "psi": "Wb",
            "psi_a": "Wb (armature flux linkage N phi_a at the window's mid-line)",
            "W_co": "J",
            "f_m": "N (attraction)",
            "newton_iterations": "-",
        },
    )
    js = path.with_suffix(".json")
    js.write_text(json.dumps(meta, indent=2, sort_keys=True, default=float) + "\n")
    return js


def read_tables(path: str | Path) -> StaticTables:
    """Read a table CSV written by :func:`write_tables` (and its JSON, if present).

    A table written before the ``psi_a`` column (:data:`COLUMNS_V1`) reads with
    ``psi_a`` all NaN.

    Parameters
    ----------
    path : str or Path

    Raises
    ------
    ValueError
        If the header is neither layout or the rows do not form a full ``x`` x ``i`` grid.
    """
    path = Path(path)
    with open(path) as fh:
        head = tuple(fh.readline().strip().split(","))
    if head not in (COLUMNS, COLUMNS_V1):
        raise ValueError(f"{path}: header {','.join(head)!r}, expected {','.join(COLUMNS)!r}")
    d = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    x, cur = np.unique(d[:, 0]), np.unique(d[:, 1])
    if d.shape[0] != x.size * cur.size:
        raise ValueError(f"{path}: {d.shape[0]} rows do not form a {x.size} x {cur.size} grid")
    d = d[np.lexsort((d[:, 1], d[:, 0]))]
    grid = {k: d[:, n].reshape(x.size, cur.size) for n, k in enumerate(head) if n >= 2}
    psi_a = grid.get("psi_a", np.full((x.size, cur.size), math.nan))
    js = path.with_suffix(".json")
    meta = json.loads(js.read_text()) if js.exists() else {"x0_m": math.nan}
    nit = grid["newton_iterations"].astype(int)
    return StaticTables(x, cur, grid["psi"], psi_a, grid["W_co"], grid["f_m"], nit, meta)
