"""``selfsense reproduce FIGURE``: a thesis figure as PNG plus its data as CSV."""

from __future__ import annotations

import sys
import time
from pathlib import Path

__all__ = ["counts_line", "register", "run"]


def register(sub) -> None:
    p = sub.add_parser(
        "reproduce", help="reproduce a simulation figure of the thesis (PNG + CSV)", description=__doc__
    )
    p.add_argument("figure", nargs="+", help='figure number(s), e.g. 5.13, or "all" or "list"')
    p.add_argument("--out", default="build/figures", help="output folder (default build/figures)")
    p.add_argument("--fast", action="store_true", help="coarser, quicker computation")
    p.add_argument(
        "--engine",
        choices=("python", "fmu"),
        default="python",
        help="engine of the arm reaches of chapters 2-4: the Python reference (default) or the "
        "arm_plant + arm_controller FMUs co-simulated (built into --fmus)",
    )
    p.add_argument("--fmus", default="build/fmus", help="folder of the arm FMUs for --engine fmu")
    p.set_defaults(func=run)


def _write_times(out: Path, walls: dict, args, probe: float) -> None:
    """``<out>/wall_times.json``: the wall time of every figure of this run (s), for
    :func:`cosim.figure_times.store`."""
    import json

    from ..results import atomic_path

    cmd = "selfsense reproduce " + " ".join(args.figure) + (" --fast" if args.fast else "")
    body = {"mode": "fast" if args.fast else "full", "probe_s": probe, "figures": walls, "command": cmd}
    with atomic_path(out / "wall_times.json") as tmp:
        tmp.write_text(json.dumps(body, indent=1) + "\n")


def run(args) -> int:
    from .. import figures
    from ..claims import evaluate_figure
    from ..figure_times import estimate_line, probe_seconds
    from ..gallery.arm import use_engine
    from ..gallery.figure import write_figure
    from ..outdir import check_dir

    if args.figure != ["list"]:
        check_dir(args.out)
    use_engine(args.engine, args.fmus)
    avail = figures.available()
    if args.figure == ["list"]:
        for num, mod in avail.items():
            import importlib

            print(f"{num:>6}  {importlib.import_module(mod).TITLE}")
        return 0
    wanted = list(avail) if args.figure == ["all"] else args.figure
    for num in wanted:
        figures.get(num)  # refused before any work if it does not exist; imported
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401  (the renderer's import, seconds, before the estimate)

    probe = probe_seconds()
    print(estimate_line(wanted, args.fast, probe), file=sys.stderr, flush=True)
    ledger: list[dict] = []
    walls: dict[str, float] = {}
    for num in wanted:
        t0 = time.perf_counter()
        mod = figures.get(num)
        data = mod.compute(fast=args.fast)
        entries = evaluate_figure(data)
        ledger += entries
        csv_path, png_path = write_figure(data, Path(args.out), claims=entries)
        walls[num] = time.perf_counter() - t0
        _write_times(Path(args.out), walls, args, probe)
        print(f"Fig. {num}: {csv_path} {png_path}", flush=True)
        for k, v in data.notes.items():
            print(f"    {k} = {v}")
        for e in entries:
            print(f"    claim {e['id']} (line {e['line']}): {e['verdict']}: {e['detail']}")
    if ledger:
        print(counts_line(ledger))
    return 0


def counts_line(entries: list[dict]) -> str:
    """``"thesis claims: 40 of 64 hold, 18 fail, 6 not comparable"``."""
    from ..claims import count

    n = count(entries)
    return (
        f"thesis claims: {n['holds']} of {len(entries)} hold, {n['fails']} fail, "
        f"{n['not comparable']} not comparable"
    )
