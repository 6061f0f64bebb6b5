"""``selfsense fem tables CASE.toml``: static tables psi(x, i), W'(x, i), f_m(x, i) as data.

One magnetostatic solve per (opening, current) with the case's materials (set
``materials.core_model = "bh"`` and ``materials.armature_model = "bh"`` for the
saturating tables), openings graded from contact to ``--x-max`` and currents from 0 to
``--i-max`` (default ``1.05 V_up / R_c``). Writes the CSV (columns ``x, i, psi, psi_a,
W_co, f_m, newton_iterations``; SI units; ``psi_a`` the armature flux linkage, docs/fem.md)
and its provenance beside it (``.json``: case file,
overrides, materials, mesh, DOFs, wall time, and the two checks: the force ``-dW'/dx``
of the table against the eggshell force, and ``int psi di`` against the FEM's
co-energy). The armature conductivity does not enter the statics: one table serves the
laminated, partial and solid armatures.
"""

from __future__ import annotations

import numpy as np

__all__ = ["add_parser", "tables"]


def add_parser(fsub) -> None:
    """Add ``tables`` to the ``fem`` subparsers ``fsub``."""
    c = fsub.add_parser(
        "tables", help="static tables psi(x, i), W'(x, i), f_m(x, i) as data", description=__doc__
    )
    c.add_argument("case", help="FEM case TOML (e.g. data/fem/cases/default.toml)")
    c.add_argument(
        "--out",
        default="build/fem/tables/tables.csv",
        help="CSV to write; provenance beside it as .json (default build/fem/tables/tables.csv)",
    )
    c.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a case key, e.g. --set materials.armature_model=bh",
    )
    c.add_argument("--x-max", type=float, default=1.0e-2, help="largest opening, m (default 0.01)")
    c.add_argument("--i-max", type=float, default=None, help="largest current, A (default 1.05 V_up / R_c)")
    c.add_argument(
        "--openings",
        default=None,
        metavar="X1,X2,...",
        help="openings, m, replacing the graded grid (increasing, first 0)",
    )
    c.add_argument(
        "--currents",
        default=None,
        metavar="I1,I2,...",
        help="currents, A, replacing the graded grid (increasing, first 0)",
    )
    c.set_defaults(func=tables)


def _grid(text, default, where: str, key: str) -> np.ndarray:
    from ..errors import InputError

    if text is None:
        return default
    try:
        g = np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise InputError(where, key, text, "comma-separated numbers") from None
    if g.size < 2 or g[0] != 0 or np.any(np.diff(g) <= 0) or not np.all(np.isfinite(g)):
        raise InputError(where, key, text, "at least 2 finite values, increasing, the first 0")
    return g


def _checks(tab) -> dict:
    from fem.tables import coenergy_force, coenergy_integral

    F, Wi = coenergy_force(tab), coenergy_integral(tab)
    k = tab.i > 0
    rel_f = np.abs(F[:, k] / tab.f_m[:, k] - 1)
    rel_w = np.abs(Wi[:, k] / tab.W_co[:, k] - 1)
    return {
        "max_rel_diff_coenergy_force_vs_eggshell": float(rel_f.max()),
        "median_rel_diff_coenergy_force_vs_eggshell": float(np.median(rel_f)),
        "max_rel_diff_int_psi_di_vs_W_co": float(rel_w.max()),
        "psi_increasing_in_i": bool(np.all(np.diff(tab.psi, axis=1) > 0)),
        "psi_decreasing_in_x": bool(np.all(np.diff(tab.psi[:, k], axis=0) < 0)),
        "psi_a_increasing_in_i": bool(np.all(np.diff(tab.psi_a, axis=1) > 0)),
        "psi_l_increasing_in_i": bool(np.all(np.diff(tab.psi - tab.psi_a, axis=1) > 0)),
        "leakage_share_at_contact": float(np.max(1 - tab.psi_a[0, k] / tab.psi[0, k])),
        "leakage_share_at_x_max": float(np.max(1 - tab.psi_a[-1, k] / tab.psi[-1, k])),
    }


def _i_max_arg(i_max) -> list:
    """``--i-max`` as given (exact, so the command reproduces the grid), none if defaulted."""
    return [] if i_max is None else [f"--i-max {i_max!r}"]


def tables(args) -> int:
    """Run ``selfsense fem tables``; returns the exit code."""
    from fem.tables import graded_currents, graded_openings, static_tables, write_tables

    from ..errors import InputError
    from ..fem_case import load_case, to_fem
    from ..outdir import check_file
    from ..progress import ProgressBar

    check_file(args.out)
    case = load_case(args.case, args.set)
    where = case["_file"]
    if not args.x_max > 0:
        raise InputError(where, "--x-max", args.x_max, "> 0 (m)")
    c, coil = case["circuit"], case["coil"]
    i_max = 1.05 * c["V_up"] / coil["R_c"] if args.i_max is None else args.i_max
    if not i_max > 0:
        raise InputError(where, "--i-max", i_max, "> 0 (A)")
    xs = _grid(args.openings, graded_openings(args.x_max), where, "--openings")
    cs = _grid(args.currents, graded_currents(i_max), where, "--currents")
    fi = to_fem(case)
    bar = ProgressBar("fem tables")
    try:
        tab = static_tables(fi.geometry, fi.N, fi.core, fi.armature, xs, cs, fi.mesh, progress=bar)
    finally:
        bar.close()
    checks = _checks(tab)
    m = case["materials"]
    js = write_tables(
        tab,
        args.out,
        {
            "case": where,
            "overrides": list(args.set),
            "x_max_m": float(xs[-1]),
            "i_max_A": float(cs[-1]),
            "core_model": m["core_model"],
            "armature_model": m["armature_model"],
            "valid_for_armatures": ["laminated", "partial", "solid"],
            "command": " ".join(
                [
                    "selfsense fem tables",
                    args.case,
                    *(f"--set {o}" for o in args.set),
                    *(["--openings " + args.openings] if args.openings else [f"--x-max {args.x_max:g}"]),
                    *(["--currents " + args.currents] if args.currents else _i_max_arg(args.i_max)),
                    f"--out {args.out}",
                ]
            ),
            "checks": checks,
        },
    )
    print(
        f"fem tables: {tab.x.size} openings x {tab.i.size} currents, "
        f"{tab.meta['solves']} solves, {tab.meta['wall_time_s']:.1f} s"
    )
    print(
        f"    -dW'/dx vs eggshell force: max {checks['max_rel_diff_coenergy_force_vs_eggshell']:.2%}"
        f", median {checks['median_rel_diff_coenergy_force_vs_eggshell']:.3%}; "
        f"int psi di vs W_co: max {checks['max_rel_diff_int_psi_di_vs_W_co']:.2%}"
    )
    print(f"    table: {args.out} (provenance {js})")
    return 0
