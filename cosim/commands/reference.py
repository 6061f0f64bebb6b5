"""``selfsense reference SCENARIO.toml``: the scenario on the monolithic lumped model."""

from __future__ import annotations

from pathlib import Path

__all__ = ["register", "run"]


def register(sub) -> None:
    p = sub.add_parser("reference", help="run a scenario on the monolithic reference model",
                       description=__doc__)
    p.add_argument("scenario", help="scenario TOML file")
    p.add_argument("--out", default=None, help="output folder (default build/reference/<name>)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key, e.g. --set circuit.V_up=40 (repeatable)")
    p.add_argument("--no-plot", action="store_true", help="skip the PNG")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..output import write_run
    from ..reference import simulate
    from ..scenario import load_scenario
    from ..summary_text import print_summary

    sc = load_scenario(args.scenario, args.overrides)
    out = Path(args.out) if args.out else Path("build/reference") / Path(args.scenario).stem
    res = simulate(sc)
    summary = dict(res.summary, engine="reference", scenario=str(args.scenario))
    write_run(out, res.time, res.columns, summary, sc["meta"]["title"] or Path(args.scenario).stem,
              plot=not args.no_plot)
    print_summary(summary, res.events)
    print(f"wrote {out}/results.csv, summary.json" + ("" if args.no_plot else ", signals.png"))
    return 0
