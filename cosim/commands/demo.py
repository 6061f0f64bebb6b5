"""``selfsense demo``: the main job on the shipped scenarios.

Until the co-simulation with FMUs lands, the demo runs the monolithic reference model
(and says so) on the high-voltage activation cases of chapter 6: the UL 1034 dynamic
test at 35 in and 39 in pull-back and the lab weight test. It prints a comparison table
and writes each run's results and plots under ``build/demo/``.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["register", "run", "DEMO_SCENARIOS"]

DEMO_SCENARIOS = ("ul1034_35in", "ul1034_39in", "lab_weights")


def register(sub) -> None:
    p = sub.add_parser("demo", help="run the main job: UL 1034 and lab tests, table and plots",
                       description=__doc__)
    p.add_argument("--out", default="build/demo", help="output folder (default build/demo)")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..output import write_run
    from ..reference import simulate
    from ..scenario import load_scenario
    from ..summary_text import format_value
    from ..thesis_data import DATA

    out = Path(args.out)
    print("selfsense demo: monolithic reference model (the FMU co-simulation replaces it "
          "once it lands)")
    rows = []
    for name in DEMO_SCENARIOS:
        path = DATA / "scenarios" / f"{name}.toml"
        sc = load_scenario(path)
        res = simulate(sc)
        summary = dict(res.summary, engine="reference", scenario=str(path))
        write_run(out / name, res.time, res.columns, summary, sc["meta"]["title"])
        rows.append((name, summary))
    keys = ("t_detect", "t_safe", "x_max", "held", "i_sb", "P_standby")
    print(f"{'scenario':<14}" + "".join(f"{k:>13}" for k in keys))
    for name, s in rows:
        print(f"{name:<14}" + "".join(f"{format_value(k, s[k]):>13}" for k in keys))
    print(f"results, summaries and plots in {out}/<scenario>/")
    return 0
