"""``selfsense run SCENARIO.toml``: the scenario as an FMI 2.0 co-simulation of the lock FMUs.

An arm case (``data/arm/*.toml``) runs as the co-simulation of ``arm_plant`` and
``arm_controller`` (built into ``--fmus`` when missing) through the same generic master,
writing what ``selfsense arm run`` (the Python reference) writes.

Writes ``results.csv`` (columns ``instance.variable``), ``summary.json`` (the run's figures
and the energy report) and ``signals.png`` into the output folder. Ctrl-C stops the run
and still writes complete files of the part done (``summary.json`` says
``"interrupted": true``). FMUs come from ``--fmus`` (build them with
``selfsense fmus build`` or pass ``--build``); without ``--fmus`` they are built once
into the per-user cache (``$XDG_CACHE_HOME/selfsense/fmus/<hash of the sources>``, else
``~/.cache/selfsense/fmus/...``) and found there, from any working folder.
"""

from __future__ import annotations

import time
from pathlib import Path

from ._args import add_scenario_args

__all__ = ["register", "run", "execute", "PLOT_NAMES", "is_arm_case", "run_arm"]

#: results.csv column -> short name used by the signals plot
PLOT_NAMES = {
    "coil.i": "i",
    "coil.V_sens": "V_sens",
    "coil.x": "x",
    "load.F_ex": "F_ex",
    "coil.f_m": "f_m",
    "circuit.mode": "mode",
    "detector.alarm": "alarm",
}


def register(sub) -> None:
    p = sub.add_parser(
        "run",
        help="run a scenario as a co-simulation of the FMUs (results, summary, plots)",
        description=__doc__,
    )
    add_scenario_args(p, "build/run", "cosim.step=5e-5")
    p.add_argument(
        "--fmus",
        default=None,
        help="folder of the FMUs (default: the per-user cache, built there on first use)",
    )
    p.add_argument("--build", action="store_true", help="build missing or outdated FMUs first")
    p.add_argument(
        "--ssp",
        default=None,
        metavar="FILE.ssp",
        help="also export the scenario's system as an SSP file (FMUs and parameters)",
    )
    p.set_defaults(func=run)


def ensure_fmus(folder, build: bool):
    """Checked ``{instance: path}``; builds first when ``build``; ``folder`` None: the
    per-user cache (:func:`fmus.build.cached_fmus`), built there if needed."""
    from ..master import fmu_paths

    if folder is None:
        from fmus.build import cached_fmus, sources_digest, user_cache_dir
        from fmus.errors import BuildError

        from ..errors import UserError

        where = user_cache_dir() / sources_digest()
        try:
            cached_fmus()
        except (BuildError, OSError) as exc:
            raise UserError(
                f"building the FMUs into {where} failed: {str(exc).splitlines()[0]} "
                "(pass --fmus FOLDER of built FMUs)"
            ) from None
        folder = where
    elif build:
        from fmus.build import build_all
        from fmus.errors import BuildError

        from ..errors import UserError

        try:
            build_all(folder)
        except BuildError as exc:
            raise UserError(f"building the FMUs into {folder} failed: {str(exc).splitlines()[0]}") from None
    return fmu_paths(folder)


def execute(
    sc: dict,
    scenario: str,
    out: Path,
    fmus: dict,
    plot: bool = True,
    title: str = "",
    quiet: bool = False,
    export=(),
):
    """Run, write the folder, return the result (its summary has the energy report)."""
    from ..lock_params import circuit_params
    from ..lumped.energy import energy_report
    from ..master import cosimulate
    from ..outdir import check_out, run_folder
    from ..output import plot_run
    from ..progress import ProgressBar
    from ..provenance import provenance
    from ..results import save_figure, write_results, write_summary

    check_out(out)
    bar = ProgressBar(f"run {Path(scenario).stem}") if not quiet else None
    t0 = time.perf_counter()
    try:
        res = cosimulate(sc, fmus, where=scenario, progress=bar)
    finally:
        if bar:
            bar.close()
    wall = time.perf_counter() - t0
    c, s = res.columns, res.summary
    s["energy"] = energy_report(
        circuit_params(sc["circuit"]),
        sc["coil"]["R_c"],
        res.time,
        c["circuit.E_supply"],
        s["t_activate"],
        s["t_safe"],
        c["circuit.P_supply"],
    )
    summary = dict(
        s,
        engine="cosim",
        scenario=str(scenario),
        step=sc["cosim"]["step"],
        coupling=sc["cosim"]["coupling"],
        **provenance(sc, wall),
    )
    res.summary = summary
    with run_folder(out) as d:
        write_results(d / "results.csv", res.time, c, export)
        write_summary(d / "summary.json", summary)
        if plot and res.time.size > 1:
            short = {PLOT_NAMES[k]: v for k, v in c.items() if k in PLOT_NAMES}
            save_figure(plot_run(res.time, short, title or Path(scenario).stem), d / "signals.png")
    return res


def is_arm_case(path) -> bool:
    """True for an arm case file (it has an ``[arm]`` table), which runs through the arm FMUs."""
    import tomllib

    try:
        with open(path, "rb") as fh:
            return isinstance(tomllib.load(fh).get("arm"), dict)
    except (OSError, tomllib.TOMLDecodeError):
        return False  # load_scenario reports the file's problem


def run_arm(args) -> int:
    """``selfsense run CASE.toml`` on an arm case: arm_plant + arm_controller co-simulated."""
    from .arm import report_case

    out = Path(args.out) if args.out else Path("build/run") / Path(args.scenario).stem
    if args.ssp:
        from fmus.build import ARM_MODELS, build_all

        from ..arm_case import load_case
        from ..arm_ssp import export_arm_ssp
        from ..arm_system import system_from_case

        export_arm_ssp(
            system_from_case(load_case(args.scenario, args.overrides)),
            build_all(args.fmus, names=ARM_MODELS),
            args.ssp,
        )
        print(f"wrote {args.ssp}")
    return report_case(args.scenario, args.overrides, out, engine="fmu", fmus=args.fmus, export=args.export)


def run(args) -> int:
    from ..export import check_formats
    from ..lumped.energy import format_energy
    from ..output import run_title
    from ..scenario import load_scenario
    from ..summary_text import interrupted_exit, print_summary

    check_formats(args.export)
    if is_arm_case(args.scenario):
        return run_arm(args)
    sc = load_scenario(args.scenario, args.overrides)
    fmus = ensure_fmus(args.fmus, args.build)
    out = Path(args.out) if args.out else Path("build/run") / Path(args.scenario).stem
    if args.ssp:
        from ..ssp import export_ssp

        export_ssp(sc, fmus, args.ssp, where=args.scenario)
        print(f"wrote {args.ssp}")
    res = execute(
        sc,
        args.scenario,
        out,
        fmus,
        plot=not args.no_plot,
        title=run_title(sc["meta"]["title"] or Path(args.scenario).stem, args.overrides),
        export=args.export,
    )
    print_summary(res.summary, res.events)
    print(format_energy(res.summary["energy"]))
    print(f"wrote {out}/results.csv, summary.json" + ("" if args.no_plot else ", signals.png"))
    return interrupted_exit(res.summary)
