"""``selfsense calibrate FEM_CASE.toml``: the lumped coil from a FEM case, in one command.

Steps, each from the case file alone:

1. statics: the table psi(x, i), W'(x, i), f_m(x, i) of the case's materials on the graded
   grid (:func:`fem.tables.static_tables`), written as ``<out>.table.csv`` (+ ``.json``);
2. training transient: the FEM switch-on of the case's armature held at contact
   (``geometry.x = 0``, ``solver.motion = false``, ``run.initial = "zero"``);
3. cells: Foster eddy cells fitted to it (:func:`cosim.lumped.fit.fit_cells`) with the
   static reluctance fixed by the table at contact, ``R_m = N^2 / L(0)`` (so the cells
   carry only the eddy currents), for ``n = 0 .. max_cells``; **criterion**: the smallest
   ``n`` whose largest current error is at most ``tol`` (default 0.5 %) of the current's
   range, else the ``n`` with the smallest error; a laminated armature (sigma = 0) gets 0.
4. with ``motion`` (``selfsense calibrate CASE --motion TRAIN.toml``): a second training run
   with the armature moving (a FEM case of its own, the same ``--set`` overrides), and the
   cells fitted to both runs at once (:func:`cosim.lumped.fit.fit_cells_runs`; the static
   current of each from the table along its own ``x(t)``, each run's error over its own
   range); the criterion then takes the larger of the two runs' errors, and when no ``n``
   meets it the fewest cells within 1e-3 of the smallest fit objective (the squared
   errors over each run's range, summed over all samples: the moving run's error does
   not fall below a floor, so the largest error stops ranking the counts).

``--motion`` may be given more than once (e.g. a separation and a 95 V activation): every
run joins the fit, each over its own range. A ``--motion`` case may also hold the armature
at an opening (``solver.motion = false``, e.g. ``training_held_95V_200um.toml``): its
static current is then the table's at that constant ``x``, and it counts as the moving
runs do (criterion, x_eddy weight).

5. with ``cell_flux = "armature"`` (``--cell-flux armature``) the cells follow the
   armature's flux, leakage apart (docs/lumped-model.md): each run's coil flux linkage
   ``psi(t)`` is split with the table's leakage column, ``psi_a(t) = psi(t) -
   psi_l(x(t), i(t))`` (``psi_l = psi - psi_a`` of the table, the same interpolant as the
   coil's), and the cells carry ``i - i_a(psi_a(t), x(t))`` driven by ``psi_a(t)`` (the
   held switch-on too: its static current is then the table's ``i_a`` at contact, not
   ``R_m``). The file gets ``cell_flux = "armature"`` in ``[eddy]``.
6. with ``x_eddy_weight > 0`` (``--x-eddy-weight W``) the objective adds ``W`` times the
   moving runs' squared x_eddy errors over their peaks (:func:`x_eddy_factors`): a current
   error at a low flux, as after a 95 V switch from the stand-by, weighs as much as the
   x_eddy error it makes. The count is then the fewest cells within 1e-3 of the least
   objective: the largest current error no longer ranks the counts (two cells already meet
   0.5 % on the partial armature, where more cells still lower the x_eddy part).

The calibration TOML holds ``[eddy]``, ``[static]``, ``[table]`` (its path) and
``[provenance]`` (case, overrides, mesh, commands, the residual of every ``n``).

With a Dask scheduler or more than one worker (:mod:`cosim.cluster`) the FEM runs of
steps 1 and 2 are tasks: the table in blocks of openings (each opening's solves are
independent of the others'), the training transient beside them; the blocks are
joined in order, so the table and the cells are those of the in-process run.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["CaseCalibration", "calibrate_case", "CELL_FLUX_CHOICES", "armature_laws", "armature_drive"]

#: The fluxes the cells can follow (``[eddy] cell_flux``).
CELL_FLUX_CHOICES = ("coil", "armature")


@dataclass
class CaseCalibration:
    """Result: the chosen fit, the residual (max error / range) of every cell count, the
    table path and the calibration path."""

    fit: object
    n_cells: int
    residuals: dict
    table: Path
    path: Path


def _inline(d: dict) -> str:
    """A TOML inline table of numbers."""
    return "{ " + ", ".join(f"{k} = {v!r}" for k, v in d.items()) + " }"


def _training_case(path: str, armature: str, overrides):
    """The held switch-on's case and its overrides."""
    from .fem_case import load_case

    over = list(overrides) + [
        f"materials.armature={armature}",
        "geometry.x=0.0",
        "solver.motion=false",
        "run.initial=zero",
    ]
    return load_case(path, over), over


def _training(path: str, armature: str, overrides, progress=None):
    """The held switch-on: (time, i, psi, its overrides)."""
    from .fem_case import simulate

    c, over = _training_case(path, armature, overrides)
    fr = simulate(c, progress=progress)
    return fr.time, fr.table["i"], fr.table["psi"], over


def _moving_training(path: str, overrides, progress=None):
    """The moving training run: (time, i, psi, x, its overrides, its x_eddy factors)."""
    from .fem_case import load_case, simulate

    case = load_case(path, list(overrides))
    fr = simulate(case, progress=progress)
    if fr.interrupted:
        raise KeyboardInterrupt
    t, i, psi, x = fr.time, fr.table["i"], fr.table["psi"], fr.table["x"]
    t0 = float(case["solver"]["hold_until"]) or float(case["load"]["t_start"])
    return t, i, psi, x, list(overrides), x_eddy_factors(t, i, psi, x, case["coil"], t0)


def x_eddy_factors(t, i, psi, x, coil: dict, t0: float) -> np.ndarray:
    """The x_eddy error over its peak per ampere of current error, at each sample (1/A).

    At a given flux linkage the eddy-displacement (5.43, :func:`fem.extraction.eddy_quantities`)
    is ``mu0 N^2 A_eq i / psi - (l + x0 + x)``, so a current error ``e`` moves it by
    ``mu0 N^2 A_eq e / psi``; over the run's peak ``max |x_eddy|`` from ``t0`` on (the
    window of ``selfsense validate``), 0 before ``t0``.

    Parameters
    ----------
    t, i, psi, x : array_like
        Time (s), current (A), flux linkage (Wb) and opening (m) of the FEM run.
    coil : dict
        The case's ``[coil]`` (``N``, ``A_eq`` in m^2, ``l`` and ``x0`` in m).
    t0 : float
        Load onset, s.

    Examples
    --------
    >>> from fem.extraction import eddy_quantities
    >>> coil = {"N": 100, "A_eq": 1e-3, "l": 1e-4, "x0": 0.0}
    >>> f = x_eddy_factors([0.0, 1.0], [0.1, 0.2], [1e-3, 1e-3], [0.0, 0.0], coil, 0.5)
    >>> float(f[0])                       # before the load onset
    0.0
    >>> xe = lambda c: eddy_quantities([c], [1e-5], [0.0], 100, 1e-3, 1e-4)["x_eddy"][0]
    >>> round(float((xe(0.2 + 1e-6) - xe(0.2)) / abs(xe(0.2)) / 1e-6 / f[1]), 6)
    1.0
    """
    from fem.extraction import eddy_quantities
    from fem.materials import MU0

    t, i, psi, x = (np.asarray(a, float) for a in (t, i, psi, x))
    N, A_eq = float(coil["N"]), float(coil["A_eq"])
    xe = eddy_quantities(i, psi / N, x, N, A_eq, float(coil["l"]), float(coil["x0"]))["x_eddy"]
    sel = t >= t0
    peak = float(np.abs(xe[sel]).max()) if sel.any() else 0.0
    if peak <= 0.0:
        return np.zeros(t.size)
    with np.errstate(divide="ignore"):
        f = MU0 * N * N * A_eq / (np.abs(psi) * peak)
    return np.where(sel & (psi != 0), f, 0.0)


def _static_current(table: Path, psi, x):
    """The table law's current (A) at each flux linkage ``psi`` (Wb) and opening ``x`` (m)."""
    from .lumped.coil_table import load_table_law

    law = load_table_law(table)
    return np.array([law.current(float(xx), float(pp)) for pp, xx in zip(psi, x)])


def armature_laws(table: Path):
    """The table's coil and armature laws ``(psi(x, i), psi_a(x, i))``
    (:class:`cosim.lumped.coil_table.TableLaw`, openings from contact); the leakage
    linkage ``psi_l`` is their difference.

    Parameters
    ----------
    table : Path
        Table CSV with the ``psi_a`` column.

    Raises
    ------
    ValueError
        If the table has no ``psi_a`` column.
    """
    from fem.tables import read_tables

    from .lumped.coil_table import TableLaw

    tab = read_tables(table)
    if not np.all(np.isfinite(tab.psi_a)):
        raise ValueError(f"{table}: no column 'psi_a' (needed for cell_flux = \"armature\")")
    x_ref = tab.meta.get("x0_m", 12.6e-6)
    return TableLaw(tab.x, tab.i, tab.psi, x_ref), TableLaw(tab.x, tab.i, tab.psi_a, x_ref)


def armature_drive(table: Path, i, psi, x):
    """The armature-flux drive of a run: ``(psi_a(t), i_a(t))`` (Wb, A).

    ``psi_a = psi - psi_l(x, i)`` with ``psi_l`` the table's leakage linkage, the
    difference of the ``psi`` and ``psi_a`` interpolants (as the coil's law: the monotone
    cubic in ``i`` is not linear in the data, so an interpolant of the ``psi - psi_a``
    column would differ), and ``i_a = i_a(psi_a, x)`` the inverse of the table's
    ``psi_a(x, .)`` (:func:`armature_laws`).

    Parameters
    ----------
    table : Path
        Table CSV with the ``psi_a`` column.
    i, psi, x : array_like
        Current (A), flux linkage (Wb) and opening (m) of the run.

    Raises
    ------
    ValueError
        If the table has no ``psi_a`` column.
    """
    law, law_a = armature_laws(table)
    psi_l = [law.psi(float(xx), float(c)) - law_a.psi(float(xx), float(c)) for xx, c in zip(x, i)]
    psi_a = np.asarray(psi, float) - np.array(psi_l)
    i_a = np.array([law_a.current(float(xx), float(p)) for p, xx in zip(psi_a, x)])
    return psi_a, i_a


def _fits(
    held, moving, table: Path, N: float, R_m: float, counts, cell_flux: str = "coil", x_weight: float = 0.0
):
    """The fit of every cell count: the held run alone (``R_m`` fixed, or for the armature's
    flux its static current), or with the moving runs (all over the table's static
    current; ``moving`` entries ``(t, i, psi, x, x_eddy factors)``, the factors in the
    objective with ``x_weight``); ``{n: (fit, max error / range)}``."""
    from .lumped.fit import fit_cells, fit_cells_runs

    t, i, psi = held
    runs = [(t, i, psi, np.zeros(t.size))] + [m[:4] for m in moving or []]
    xe = [None] + [m[4] for m in moving or []]
    if cell_flux == "armature":
        runs = [(r[0], r[1], *armature_drive(table, r[1], r[2], r[3])) for r in runs]
    elif moving is None:
        return {n: (f, f.max_err / f.i_range) for n in counts for f in [fit_cells(t, i, psi, N, n, R_m)]}
    else:
        runs = [(r[0], r[1], r[2], _static_current(table, r[2], r[3])) for r in runs]
    if len(runs) == 1:
        return {n: (f, f.max_err / f.i_range) for n in counts for f in [fit_cells_runs(runs, N, n)]}
    fits = {n: fit_cells_runs(runs, N, n, x_eddy=xe, x_eddy_weight=x_weight) for n in counts}
    return {n: (f, max(f.per_run)) for n, f in fits.items()}


def _fallback(fits: dict, residuals: dict, joint: bool) -> int:
    """The cell count when none meets the criterion: the smallest largest error, or for a
    joint fit the fit's own objective (:attr:`cosim.lumped.fit.Fit.cost`): the fewest
    cells within 1e-3 of its smallest value."""
    if not joint:
        return min(residuals, key=lambda k: residuals[k])
    cost = {n: f.cost for n, f in fits.items()}
    best = min(cost.values())
    return min(n for n, c in cost.items() if c <= best * (1 + 1e-3))


def _table_block(path: str, overrides, xs, cs, progress=None):
    """The static table of the case on the openings ``xs`` (a block of the grid)."""
    from fem.tables import static_tables

    from .fem_case import load_case, to_fem

    fi = to_fem(load_case(path, overrides))
    return static_tables(fi.geometry, fi.N, fi.core, fi.armature, xs, cs, fi.mesh, progress)


def _join(blocks):
    """One table from blocks of consecutive openings."""
    from fem.tables import StaticTables

    cat = lambda name: np.concatenate([getattr(b, name) for b in blocks])  # noqa: E731
    meta = dict(blocks[0].meta)
    meta["ndof_max"] = max(b.meta["ndof_max"] for b in blocks)
    meta["solves"] = sum(b.meta["solves"] for b in blocks)
    meta["wall_time_s"] = sum(b.meta["wall_time_s"] for b in blocks)  # summed over the workers
    cols = [cat(k) for k in ("psi", "psi_a", "W_co", "f_m", "newton_iterations")]
    return StaticTables(cat("x"), blocks[0].i, *cols, meta)


def _fem_runs(path: str, overrides, armature: str, xs, cs, dask: dict | None, progress=None):
    """The table and the training transient, in this process or as Dask tasks;
    ``progress(fraction)`` of the FEM work (in this process: the table as its first 80 %)."""
    from .cluster import map_runs

    if dask is None:
        share = (lambda f: progress(0.8 * f), lambda f: progress(0.8 + 0.2 * f)) if progress else (None, None)
        table = _table_block(path, overrides, xs, cs, share[0])
        return table, _training(path, armature, overrides, share[1])
    n_blocks = max(1, min(xs.size // 2, 2 * dask.get("workers", 2)))  # static_tables needs 2 openings
    edges = np.linspace(0, xs.size, n_blocks + 1).round().astype(int)
    args = [(path, list(overrides), xs[a:b], cs) for a, b in zip(edges[:-1], edges[1:])]
    tasks = [(_training, (path, armature, list(overrides)))] + [(_table_block, a) for a in args]
    done = (lambda k, n: progress(k / n)) if progress else None
    where = dask.get("scheduler"), dask.get("workers", 2)
    out = map_runs(_call, tasks, *where, progress=done, name="selfsense-calibrate")
    return _join(out[1:]), out[0]


def _call(fn, args):
    return fn(*args)


def _toml_text(src: dict, how: dict, fit, n: int, residuals: dict) -> str:
    """The calibration TOML of the chosen fit (``src``: case, table, overrides, mesh;
    ``how``: the motion runs, the cell flux, the criterion's tolerance, ``R_m``)."""
    motions, moving, cell_flux, tol = how["motions"], how["moving"], how["cell_flux"], how["tol"]
    fmt = lambda a: "[" + ", ".join(f"{v:.9g}" for v in a) + "]"  # noqa: E731
    cmd = f"selfsense calibrate {src['path']}" + "".join(f" --motion {m}" for m in motions)
    if cell_flux != "coil":  # the full command (the older files carry it written by hand)
        cmd += "".join(f" --set {o}" for o in src["overrides"])
        cmd += f" --cells {how['max_cells']} --cell-flux {cell_flux}"
    if how["x_eddy_weight"] > 0.0:
        cmd += f" --x-eddy-weight {how['x_eddy_weight']:g}"
    if not moving and cell_flux == "coil":
        rm_note = "fixed in the fit"
    else:
        rm_note = "the table's static current in the fit"
    if how["x_eddy_weight"] > 0.0:
        tol_text = "the fewest cells within 1e-3 of the least fit objective (current and x_eddy errors)"
    else:
        crit_note = (
            ""
            if not moving
            else f" in {'both' if len(moving) == 1 else 'all'} runs, else the fewest cells within 1e-3 "
            "of the least fit objective"
        )
        tol_text = f"smallest n with max current error <= {tol:g} of its range{crit_note}"
    flux_line = (
        ""
        if cell_flux == "coil"
        else (f'cell_flux = "{cell_flux}"   # driven by psi_a(t) = psi(t) - psi_l(x(t), i(t)) of the table\n')
    )
    text = (
        f'source = "{cmd}"\n\n'
        f"[eddy]\nR_e = {fmt(fit.R_e)}   # A/Wb\nG_e = {fmt(fit.G_e)}   # S\n{flux_line}"
        f"# time constants G_e/R_e (s): {fmt(fit.tau)}\n\n"
        f"[static]\nR_m = {how['R_m']:.9g}   # A/Wb, N^2 / L(0) of the table ({rm_note})\n"
        f"rms_error_A = {fit.rms:.3g}\nmax_error_A = {fit.max_err:.3g}\n"
        f"i_range_A = {fit.i_range:.6g}\n\n"
        f'[table]\npath = "{src["table"].name}"   # coil.model = "table", coil.table (beside this file)\n\n'
        f'[provenance]\ncase = "{src["path"]}"\narmature = "{src["armature"]}"\n'
        f"overrides = {json.dumps(src['overrides'])}\n"
        f"training_overrides = {json.dumps(src['over'])}\n"
        f"mesh = {_inline(src['mesh'])}\n"
        f'criterion = "{tol_text}"\n'
        f"cells = {n}\n"
        f"max_error_over_range = {_inline({f'n{k}': float(f'{v:.6g}') for k, v in residuals.items()})}\n"
    )
    if moving:
        per_run = [float(f"{v:.6g}") for v in fit.per_run]
        rms_run = [float(f"{v:.6g}") for v in fit.per_run_rms]
        case = f'"{motions[0]}"' if len(motions) == 1 else json.dumps(motions)
        names = "held switch-on, moving run" if len(motions) == 1 else "held switch-on, then the motion cases"
        text += (
            f"motion_case = {case}\nmotion_overrides = {json.dumps(moving[0][4])}\n"
            f"max_error_over_range_per_run = {per_run}   # {names} (cells = {n})\n"
        )
        if cell_flux != "coil":
            text += f"rms_error_over_range_per_run = {rms_run}\n"
        x_run = [float(f"{v:.6g}") for v in fit.per_run_x_eddy[1:]]
        text += (
            f"max_x_eddy_error_over_peak_per_run = {x_run}   # the motion cases\n"
            f"x_eddy_weight = {how['x_eddy_weight']:g}   # of their x_eddy errors in the fit's objective\n"
        )
    return text


def calibrate_case(
    path: str,
    out: str,
    overrides=(),
    max_cells: int = 6,
    tol: float = 0.005,
    openings=None,
    currents=None,
    dask: dict | None = None,
    progress=None,
    motion=None,
    log=None,
    cell_flux: str = "coil",
    x_eddy_weight: float = 0.0,
) -> CaseCalibration:
    """Regenerate the lumped coil of a FEM case (see the module docstring).

    Parameters
    ----------
    path : str
        FEM case TOML.
    out : str
        Calibration TOML to write; the table goes to ``<out stem>.table.csv``.
    overrides : sequence of str
        ``--set`` overrides of the case.
    max_cells : int
        Largest number of cells tried.
    tol : float
        Cell-count criterion: largest current error / range (-).
    openings, currents : array_like, optional
        Grids of the table (default: :func:`fem.tables.graded_openings` to 10 mm and
        :func:`fem.tables.graded_currents` to ``1.05 V_up / R_c``).
    dask : dict, optional
        ``{"scheduler": address or None, "workers": n}``: run the FEM on Dask
        (:mod:`cosim.cluster`); None: in this process.
    progress : callable, optional
        ``progress(fraction)`` of the FEM runs (the table and the training transient).
    motion : str or sequence of str, optional
        FEM case TOML(s) of training runs with the armature moving (their
        ``solver.motion`` on), run with ``overrides``; the cells are then fitted to the
        held switch-on and these runs at once.
    log : callable, optional
        Called with :func:`cosim.calibrate_estimate.estimate_line` before the FEM runs
        start (None: no estimate).
    cell_flux : {"coil", "armature"}
        The flux the cells follow (module docstring, step 5).
    x_eddy_weight : float
        Weight of the moving runs' x_eddy errors in the fit's objective (module
        docstring, step 6; 0: the current alone).
    """
    if not (x_eddy_weight >= 0.0 and math.isfinite(x_eddy_weight)):
        raise ValueError(f"x_eddy_weight {x_eddy_weight!r}: expected a finite number >= 0")
    if cell_flux not in CELL_FLUX_CHOICES:
        raise ValueError(f"cell_flux {cell_flux!r}: expected one of {', '.join(CELL_FLUX_CHOICES)}")
    motions = [] if motion is None else [motion] if isinstance(motion, str) else list(motion)
    from fem.tables import graded_currents, graded_openings, write_tables

    from .fem_case import load_case, to_fem
    from .results import atomic_path

    case = load_case(path, overrides)
    fi = to_fem(case)
    coil, circ = case["coil"], case["circuit"]
    xs = graded_openings(1e-2) if openings is None else np.asarray(openings, float)
    cs = (
        graded_currents(1.05 * circ["V_up"] / coil["R_c"])
        if currents is None
        else np.asarray(currents, float)
    )
    armature = case["materials"]["armature"]
    if log is not None:
        from .calibrate_estimate import estimate_line

        log(estimate_line(str(path), overrides, xs, cs, max_cells, dask))
    tab, (t, i, psi, over) = _fem_runs(str(path), overrides, armature, xs, cs, dask, progress)
    out = Path(out)
    table = out.with_name(out.stem + ".table.csv")
    write_tables(
        tab,
        table,
        {"case": str(path), "overrides": list(overrides), "command": f"selfsense calibrate {path}"},
    )
    L0 = tab.psi[0, 1] / tab.i[1]
    R_m = coil["N"] ** 2 / L0
    moving = [_moving_training(str(m), overrides) for m in motions]
    counts = range(0, max_cells + 1 if fi.armature.sigma > 0 else 1)
    runs = [(*m[:4], m[5]) for m in moving] or None
    got = _fits((t, i, psi), runs, table, coil["N"], R_m, counts, cell_flux, x_eddy_weight)
    fits, residuals = {n: f for n, (f, _) in got.items()}, {n: r for n, (_, r) in got.items()}
    ok = [n for n in sorted(residuals) if residuals[n] <= tol] if x_eddy_weight == 0.0 else []
    n = ok[0] if ok else _fallback(fits, residuals, bool(moving))
    mesh = {k: case["mesh"][k] for k in ("h_core", "h_air", "h_skin", "n_gap", "refine")}
    text = _toml_text(
        dict(path=path, table=table, armature=armature, overrides=list(overrides), over=over, mesh=mesh),
        dict(
            motions=motions,
            moving=moving,
            cell_flux=cell_flux,
            tol=tol,
            R_m=R_m,
            max_cells=max_cells,
            x_eddy_weight=x_eddy_weight,
        ),
        fits[n],
        n,
        residuals,
    )
    with atomic_path(out) as tmp:
        tmp.write_text(text)
    return CaseCalibration(fits[n], n, residuals, table, out)
