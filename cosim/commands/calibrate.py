"""``selfsense calibrate RESULTS.csv``: fit the lumped coil's eddy cells to a FEM
transient with the armature held (``selfsense fem run`` output or ``data/fem/*.csv``).

``selfsense calibrate FEM_CASE.toml``: regenerate the whole lumped coil from a FEM case
(static table, held switch-on, cells with the count chosen by a stated criterion,
provenance; :mod:`cosim.calibrate_case`)."""

from __future__ import annotations

import sys
from pathlib import Path

from ..cluster import add_options

__all__ = ["register", "run"]


def register(sub) -> None:
    p = sub.add_parser(
        "calibrate", help="fit lumped eddy cells to a held-armature FEM transient", description=__doc__
    )
    p.add_argument(
        "results",
        help="results.csv with time, i and psi columns (armature held), or a "
        "FEM case TOML: statics, training transient and cells regenerated "
        "(--cells is then the most tried)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a key of the FEM case (with a case TOML)",
    )
    p.add_argument("--N", type=float, default=870.0, help="turns (default 870, Table 6.1)")
    p.add_argument(
        "--A-eq",
        dest="A_eq",
        type=float,
        default=0.0016,
        help="equivalent cross-section, m^2 (default 0.0016, Table 6.1)",
    )
    p.add_argument("--cells", type=int, default=4, help="number of Foster eddy cells (default 4)")
    p.add_argument(
        "--static",
        default=None,
        metavar="CSV",
        help="a transient of the same coil without eddy currents (laminated armature) "
        "that fixes the static reluctance; fitted with the cells when omitted",
    )
    p.add_argument(
        "--motion",
        action="append",
        default=[],
        metavar="CASE",
        help="with a case TOML: a FEM case of a further training run, the armature moving or "
        "held at an opening (solver.motion = false), with the same --set overrides; the cells "
        "are fitted to it and the held switch-on at once (repeatable)",
    )
    p.add_argument(
        "--x-eddy-weight",
        type=float,
        default=0.0,
        metavar="W",
        help="with a case TOML and --motion: weight of those runs' x_eddy errors (over "
        "their peaks) in the fit's objective beside the current errors (default 0: the current alone)",
    )
    p.add_argument(
        "--cell-flux",
        dest="cell_flux",
        choices=("coil", "armature"),
        default="coil",
        help="with a case TOML: the flux the cells follow, the coil's (default) or the armature's "
        "(leakage apart, from the table's psi_a; writes [eddy] cell_flux)",
    )
    p.add_argument("--out", required=True, help="calibration TOML to write")
    add_options(p, "FEM runs of a case TOML (table blocks, training transient)", workers=1, local=False)
    p.set_defaults(func=run)


def _series(path: str):
    from ..errors import UserError
    from ..results import read_results

    p = Path(path)
    if not p.is_file():
        raise UserError(f"{p}: no such file")
    try:
        d = read_results(p)
    except ValueError as exc:
        raise UserError(f"{p}: not a results CSV of numbers ({exc})") from None
    for k in ("time", "i", "psi"):
        if k not in d:
            raise UserError(f"{p}: column {k!r} is missing (need time, i, psi)")
    if "x" in d and float(d["x"].max() - d["x"].min()) > 0.0:
        raise UserError(
            f"{p}: the armature moves (column x is not constant); calibrate on a held-armature transient"
        )
    return d


def _run_case(args) -> int:
    from ..calibrate_case import calibrate_case
    from ..cluster import check_options, in_process
    from ..errors import UserError

    if not 0 <= args.cells <= 8:
        raise UserError(f"--cells {args.cells}: expected an integer from 0 to 8 (the most tried)")
    if not (0.0 <= args.x_eddy_weight < float("inf")):
        raise UserError(f"--x-eddy-weight {args.x_eddy_weight}: expected a finite number >= 0")
    if args.x_eddy_weight > 0.0 and not args.motion:
        raise UserError("--x-eddy-weight needs --motion (the x_eddy errors are the moving runs')")
    check_options(args)
    dask = None if in_process(args) else {"scheduler": args.scheduler, "workers": args.workers}
    from ..progress import ProgressBar

    bar = ProgressBar("calibrate")
    try:
        r = calibrate_case(
            args.results,
            args.out,
            args.set,
            max_cells=args.cells,
            dask=dask,
            progress=bar,
            motion=args.motion,
            log=lambda line: print(line, file=sys.stderr, flush=True),
            cell_flux=args.cell_flux,
            x_eddy_weight=args.x_eddy_weight,
        )
    finally:
        bar.close()
    crit = (
        "the fewest cells within 1e-3 of the least fit objective, current and x_eddy errors"
        if args.x_eddy_weight > 0.0
        else "smallest n with max current error <= 0.5 % of its range"
        + (", of every training run" if args.motion else "")
    )
    print(
        f"{r.n_cells} cells (criterion: {crit}); "
        "max error / range by n: " + ", ".join(f"{k}: {v:.3%}" for k, v in r.residuals.items())
    )
    print(f"wrote {r.path} and the static table {r.table}")
    return 0


def run(args) -> int:
    from ..outdir import check_file

    check_file(args.out)
    if str(args.results).endswith(".toml"):
        return _run_case(args)
    if args.motion or args.cell_flux != "coil" or args.x_eddy_weight != 0.0:
        from ..errors import UserError

        opt = (
            f"--motion {args.motion[0]}"
            if args.motion
            else f"--cell-flux {args.cell_flux}"
            if args.cell_flux != "coil"
            else f"--x-eddy-weight {args.x_eddy_weight:g}"
        )
        raise UserError(f"{opt}: needs a FEM case TOML to calibrate from, not {args.results}")
    from ..calibration import write_calibration
    from ..errors import UserError
    from ..lumped.fit import fit_cells

    if not 0 <= args.cells <= 12:
        raise UserError(f"--cells {args.cells}: expected an integer from 0 to 12")
    if not (args.N > 0 and args.A_eq > 0):
        raise UserError("--N and --A-eq: expected numbers > 0")
    d = _series(args.results)
    R_m = None
    if args.static:
        s = _series(args.static)
        R_m = fit_cells(s["time"], s["i"], s["psi"], args.N, 0).R_m
    try:
        fit = fit_cells(d["time"], d["i"], d["psi"], args.N, args.cells, R_m)
    except ValueError as exc:
        raise UserError(f"{args.results}: {exc}") from None
    src = f"selfsense calibrate {args.results} --cells {args.cells}" + (
        f" --static {args.static}" if args.static else ""
    )
    path = write_calibration(args.out, fit, args.A_eq, src)
    print(f"{len(fit.R_e)} cells, time constants (ms): " + ", ".join(f"{1e3 * v:.3g}" for v in fit.tau))
    print(f"current error: max {fit.max_err / fit.i_range:.3%} of its range, rms {fit.rms:.3g} A")
    print(f"wrote {path}")
    return 0
