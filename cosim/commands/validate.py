"""``selfsense validate [VARIANT ...]``: the FEM against the lumped coils on held-out runs.

Profiles (``--profiles``, :mod:`cosim.validate_profiles`): the 16 N separation from a held
100 um opening, the 16 N separations from contact at Z_x = 1100 and 3000 ohm, the
Table 5.3 60 N step, the recovery by 95 V at 8, 12 and 16 ms, a 30 N/ms ramp at 50 mA;
stored FEM curves under ``data/fem`` that no fit saw (``--regenerate`` reruns the FEM,
about 4 s a run at the step-converged 5e-5 s, and rewrites them). Coils: analytic and table
law, each with and without the variant's eddy cells, and the baseline ``analytic+curve``
(thesis 5.44 with the FEM run's own x_eddy(t) replayed; reported beside the calibrated
coil, not counted in the exit code); modes ``replay`` (the FEM's x(t) imposed) and
``coupled`` (the monolithic reference). Writes ``validate.csv``,
``validate.md`` (the metrics against the required bounds) and ``overlay_<variant>.png``
(V_sens, x, x_eddy: FEM, the calibrated coil, the analytic coil with cells). Exit code 1
when a calibrated coil misses a bound (:mod:`cosim.validate`).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from ..cluster import add_options

__all__ = ["register", "run"]

COLUMNS = (
    "profile",
    "variant",
    "coil",
    "mode",
    "calibrated",
    "passed",
    "dip_fem_V",
    "dip_lumped_V",
    "V_rms_over_dip",
    "dip_rel",
    "x_over_xmax",
    "x_eddy_over_peak",
    "t_alarm_fem_s",
    "t_alarm_lumped_s",
    "t_alarm_s",
    "t_glr_fem_s",
    "t_glr_lumped_s",
    "t_glr_s",
    "held_same",
    "psi_nrmse",
    "i_nrmse",
    "x_nrmse",
)


def register(sub) -> None:
    from ..validate import VARIANTS
    from ..validate_profiles import PROFILES

    p = sub.add_parser(
        "validate", help="FEM against the calibrated lumped coils on held-out runs", description=__doc__
    )
    p.add_argument(
        "variants",
        nargs="*",
        default=list(VARIANTS),
        metavar="VARIANT",
        help=f"armatures ({', '.join(VARIANTS)}; default all)",
    )
    p.add_argument("--out", default="build/validate", help="output folder (default build/validate)")
    p.add_argument(
        "--coils",
        nargs="+",
        default=None,
        metavar="COIL",
        help="lumped coils to compare (analytic, analytic+cells, table, table+cells, and the "
        "baselines analytic+curve: 5.44 with the FEM's x_eddy(t), table+curve: its part the "
        "table does not hold; default all)",
    )
    p.add_argument(
        "--profiles",
        nargs="+",
        default=None,
        metavar="PROFILE",
        help="held-out FEM profiles (default all: " + ", ".join(PROFILES) + ")",
    )
    p.add_argument(
        "--regenerate",
        action="store_true",
        help="rerun the FEM of the profiles (but the shipped separation) and rewrite "
        "data/fem/validation/*.csv first",
    )
    p.add_argument(
        "--saturation",
        action="store_true",
        help="also the 95 V B-H activation: the saturated-regime cells "
        "(data/calibration/fem_solid_bh.toml) on a held-out held-armature run and on the "
        "moving B-H recovery (solid and laminated); writes saturation.csv/.md",
    )
    p.add_argument(
        "--refit",
        type=int,
        default=None,
        metavar="N",
        help="with --saturation: refit N saturated-regime cells on the training run and "
        "rewrite data/calibration/fem_solid_bh.toml first",
    )
    p.add_argument(
        "--cell-flux",
        choices=("coil", "armature"),
        default="coil",
        help="with --refit: the flux the refitted cells follow, the coil's (default) or the "
        "armature's (psi_a of the B-H table, leakage apart)",
    )
    p.add_argument("--no-plot", action="store_true", help="skip the overlay plots")
    p.add_argument(
        "--rerun",
        action="store_true",
        help="compute the FEM of the selected profiles again from their cases (one FEM run "
        "per profile and variant, on Dask with --workers/--scheduler) instead of reading "
        "the stored CSVs",
    )
    add_options(p, "FEM runs of --rerun", workers=1, local=False)
    p.set_defaults(func=run)


def _fmt(v) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.4g}"
    return str(v)


def _value(row, k):
    if k in ("profile", "variant", "coil", "mode", "calibrated"):
        return getattr(row, k)
    if k == "passed":
        return row.passed()
    v = row.metrics.get(k, math.nan)
    return v if isinstance(v, bool) else float(v)


def _markdown(rows) -> str:
    from ..validate import BOUNDS

    lines = [
        "# selfsense validate: FEM against the lumped coils (held-out FEM profiles)",
        "",
        "Bounds: "
        + ", ".join(f"`{k}` <= {v:g}" for k, v in BOUNDS.items())
        + ", the same held verdict. Only calibrated coils (table law with the variant's cells) "
        "count for the exit code.",
        "",
        "| " + " | ".join(COLUMNS) + " |",
        "|" + "---|" * len(COLUMNS),
    ]
    lines += ["| " + " | ".join(_fmt(_value(r, k)) for k in COLUMNS) + " |" for r in rows]
    return "\n".join(lines + _baseline_lines(rows)) + "\n"


def _baseline_lines(rows) -> list[str]:
    """The baselines (5.44 with the FEM's own x_eddy(t)) beside the calibrated coil: V_sens
    RMS / dip and the dip error of each, per profile, variant and mode."""
    from ..validate import BASELINES

    cal = {(r.profile, r.variant, r.mode): r for r in rows if r.calibrated}
    pairs = [(b, cal.get((b.profile, b.variant, b.mode))) for b in rows if b.coil in BASELINES]
    if not pairs:
        return []
    out = [
        "",
        "## Baselines (thesis 5.44, the FEM run's own x_eddy(t) replayed) and the calibrated coil",
        "",
        "`analytic+curve`: the analytic law with the FEM's x_eddy; `table+curve`: the table law "
        "with the part of it the table does not hold. Not counted in the exit code: a baseline "
        "has seen the FEM run it is compared with.",
        "",
        "| profile | variant | baseline | mode | V_sens RMS / dip: baseline | calibrated "
        "| dip: baseline | calibrated |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for b, c in pairs:
        cv = (f"{c.metrics['V_rms_over_dip']:.2%}", f"{c.metrics['dip_rel']:.2%}") if c else ("-", "-")
        out.append(
            f"| {b.profile} | {b.variant} | {b.coil} | {b.mode} | {b.metrics['V_rms_over_dip']:.2%} "
            f"| {cv[0]} | {b.metrics['dip_rel']:.2%} | {cv[1]} |"
        )
    return out


def _overlay(profile, variant, rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..results import save_figure

    pick = [r for r in rows if r.profile == profile and r.variant == variant and r.mode == "coupled"]
    if not pick:
        return
    fem, t = pick[0].curves["fem"], pick[0].curves["t"] * 1e3
    fig, ax = plt.subplots(3, 1, figsize=(6.4, 7.5), sharex=True)
    for k, (q, scale, lab) in enumerate(
        (("V_sens", 1, "V_sens (V)"), ("x", 1e3, "x (mm)"), ("x_eddy", 1e6, "x_eddy (um)"))
    ):
        ax[k].plot(t, fem[q] * scale, "k", lw=2, label="FEM")
        for r in pick:
            ax[k].plot(
                t,
                r.curves["lumped"][q] * scale,
                lw=1,
                label=f"{r.coil}{' (calibrated)' if r.calibrated else ''}",
            )
        ax[k].set_ylabel(lab)
    ax[0].legend(fontsize=7)
    from ..validate_profiles import PROFILES

    ax[0].set_title(f"{variant} armature, {PROFILES[profile].title}, coupled", fontsize=9)
    ax[-1].set_xlabel("t (ms)")
    fig.tight_layout()
    save_figure(fig, path)


def _rows(args, coils):
    from ..errors import UserError
    from ..validate import validate_profile
    from ..validate_profiles import PROFILES, regenerate

    names = list(args.profiles or PROFILES)
    for n in names:
        if n not in PROFILES:
            raise UserError(f"validate: --profiles {n!r}: expected one of {', '.join(PROFILES)}")
    if args.regenerate:
        regenerate([n for n in names if n != "separation"])
    pairs = [(n, v) for n in names for v in args.variants if v in PROFILES[n].variants]
    fem: dict = {}
    if args.rerun:
        from ..cluster import check_options, in_process
        from ..validate_rerun import rerun_profiles

        check_options(args)
        dask = None if in_process(args) else {"scheduler": args.scheduler, "workers": args.workers}
        from ..progress import ProgressBar

        bar = ProgressBar("validate --rerun")
        try:
            log = lambda line: print(line, file=sys.stderr, flush=True)  # noqa: E731
            fem = rerun_profiles(pairs, dask=dask, progress=bar, log=log)
        finally:
            bar.close()
    return [r for n, v in pairs for r in validate_profile(n, v, coils, fem=fem.get((n, v)))]


def _saturation(args, out: Path) -> list:
    """The saturated-regime rows (``--saturation``); returns the failed calibrated ones."""
    if not args.saturation:
        return []
    from .. import validate_saturation as sat
    from ..errors import UserError

    if args.regenerate:
        for name in sat.RUNS:
            sat.fem_activation(name, write=True)
        for arm in sat.RECOVERY_COILS:
            sat.fem_recovery(arm, write=True)
    if args.refit is not None:
        if not 0 <= args.refit <= 8:
            raise UserError(f"validate: --refit {args.refit}: expected 0 .. 8 cells")
        sat.write_saturated(args.refit, cell_flux=args.cell_flux)
    rows = sat.validate_saturation() + sat.validate_recovery()
    sat.write_tables(rows, out)
    for r in rows:
        if r.calibrated:
            x = r.metrics["x_over_xmax"]
            print(
                f"{r.run:18s} {r.armature:9s} {r.mode:7s} {r.coil:17s} {'pass' if r.passed() else 'FAIL'}: "
                f"i NRMSE {r.metrics['i_nrmse']:.2%}, t(f_m = F_ex) {r.metrics['t_force_rel']:.2%}"
                + ("" if math.isnan(x) else f", x/x_max {x:.2%}")
            )
    print(f"    table: {out / 'saturation.md'}")
    return [r for r in rows if r.calibrated and not r.passed()]


def run(args) -> int:
    from ..errors import UserError
    from ..results import atomic_path
    from ..validate import BASELINES, COILS, VARIANTS

    for v in args.variants:
        if v not in VARIANTS:
            raise UserError(f"validate: variant {v!r}: expected one of {', '.join(VARIANTS)}")
    coils = tuple(args.coils or COILS)
    for c in coils:
        if c not in COILS:
            raise UserError(f"validate: --coils {c!r}: expected one of {', '.join(COILS)}")
    from ..outdir import check_dir

    check_dir(args.out)
    rows = _rows(args, coils)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with atomic_path(out / "validate.csv") as tmp:
        tmp.write_text(
            ",".join(COLUMNS)
            + "\n"
            + "".join(",".join(_fmt(_value(r, k)) for k in COLUMNS) + "\n" for r in rows)
        )
    with atomic_path(out / "validate.md") as tmp:
        tmp.write_text(_markdown(rows))
    if not args.no_plot:
        for pv in dict.fromkeys((r.profile, r.variant) for r in rows):
            _overlay(*pv, rows, out / f"overlay_{pv[0]}_{pv[1]}.png")
    failed = [r for r in rows if r.calibrated and not r.passed()]
    failed += _saturation(args, out)
    for r in rows:
        if r.calibrated or r.coil in BASELINES:
            print(
                f"{r.profile:14s} {r.variant:10s} {r.coil:14s} {r.mode:8s} "
                f"{('pass' if r.passed() else 'FAIL') if r.calibrated else 'base'}: "
                f"V_rms/dip {r.metrics['V_rms_over_dip']:.2%}, dip {r.metrics['dip_rel']:.2%}, "
                f"x_eddy {r.metrics['x_eddy_over_peak']:.2%}"
            )
    print(f"    table: {out / 'validate.md'}")
    if not any(r.calibrated for r in rows):
        print("validate: no calibrated coil among these rows")
    return 1 if failed else 0
