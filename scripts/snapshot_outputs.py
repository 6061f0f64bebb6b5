"""Snapshot every shipped output and compare two snapshots (a refactor's safety net).

``python scripts/snapshot_outputs.py write DIR`` runs ``selfsense reproduce all --fast``
and every shipped scenario through ``selfsense run`` and ``selfsense reference`` into
DIR; ``python scripts/snapshot_outputs.py compare OLD NEW`` compares every CSV and JSON of
the two snapshots and prints, per file, whether it is bitwise equal, equal within
``--rtol`` (default 1e-12 relative to the column's largest magnitude), or different.
Exit 0 when every file is equal within the tolerance, 1 otherwise. Wall-clock fields
(``wall_time``), the package version and the input paths (``scenario``: the checkout
it ran from) are ignored.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
IGNORED_KEYS = {
    "wall_time",
    "wall_time_s",
    "version",
    "command",
    "scenario_hash",
    "elapsed_s",
    "time_per_step_s",
    "time_per_solve_s",
    "scenario",
}


def write(out: Path) -> None:
    """Run every figure (fast) and every shipped scenario into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    run = [sys.executable, "-m", "cosim"]
    subprocess.run(run + ["reproduce", "all", "--fast", "--out", str(out / "figures")], check=True, cwd=ROOT)
    for scenario in sorted((ROOT / "data" / "scenarios").glob("*.toml")):
        for engine in ("run", "reference"):
            subprocess.run(
                run
                + [engine, str(scenario), "--no-plot", "--out", str(out / engine / scenario.stem)]
                + (["--build"] if engine == "run" else []),
                check=True,
                cwd=ROOT,
            )


def _read_csv(path: Path) -> tuple[list[str], list[list[str]]]:
    with path.open(newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def _num(s: str) -> float | None:
    try:
        return float(s)
    except ValueError:
        return None


def compare_csv(a: Path, b: Path, rtol: float) -> str:
    """'bitwise', 'within rtol (max rel ...)' or a reason for the difference."""
    if a.read_bytes() == b.read_bytes():
        return "bitwise"
    ha, ra = _read_csv(a)
    hb, rb = _read_csv(b)
    if ha != hb:
        return f"DIFFERENT header {ha} vs {hb}"
    if len(ra) != len(rb):
        return f"DIFFERENT rows {len(ra)} vs {len(rb)}"
    worst = 0.0
    for j, name in enumerate(ha):
        col_a = [_num(r[j]) for r in ra]
        col_b = [_num(r[j]) for r in rb]
        if any((x is None) != (y is None) for x, y in zip(col_a, col_b)):
            return f"DIFFERENT text in column {name}"
        if all(x is None for x in col_a):
            if [r[j] for r in ra] != [r[j] for r in rb]:
                return f"DIFFERENT text in column {name}"
            continue
        scale = max((abs(x) for x in col_a if x is not None and math.isfinite(x)), default=0.0) or 1.0
        for x, y in zip(col_a, col_b):
            if x is None or x == y or (math.isnan(x) and math.isnan(y)):
                continue
            worst = max(worst, abs(x - y) / scale)
    if worst <= rtol:
        return f"within rtol (max rel {worst:.2e})"
    return f"DIFFERENT max rel {worst:.2e} > {rtol:g}"


def _flatten(obj, prefix=""):
    if isinstance(obj, dict):
        for k, v in obj.items():
            if k in IGNORED_KEYS:
                continue
            yield from _flatten(v, f"{prefix}{k}.")
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _flatten(v, f"{prefix}{i}.")
    else:
        yield prefix.rstrip("."), obj


def compare_json(a: Path, b: Path, rtol: float) -> str:
    fa = dict(_flatten(json.loads(a.read_text())))
    fb = dict(_flatten(json.loads(b.read_text())))
    if fa.keys() != fb.keys():
        return f"DIFFERENT keys {sorted(fa.keys() ^ fb.keys())}"
    worst = 0.0
    for k, x in fa.items():
        y = fb[k]
        if x == y:
            continue
        if isinstance(x, (int, float)) and isinstance(y, (int, float)) and not isinstance(x, bool):
            worst = max(worst, abs(x - y) / max(abs(x), 1e-300))
        else:
            return f"DIFFERENT {k}: {x!r} vs {y!r}"
    if worst == 0.0:
        return "equal"
    return (
        f"within rtol (max rel {worst:.2e})" if worst <= rtol else f"DIFFERENT max rel {worst:.2e} > {rtol:g}"
    )


def compare(old: Path, new: Path, rtol: float) -> int:
    files = sorted(p.relative_to(old) for p in old.rglob("*") if p.suffix in (".csv", ".json"))
    missing = [f for f in files if not (new / f).exists()]
    bad = len(missing)
    counts: dict[str, int] = {}
    for f in missing:
        print(f"{f}: MISSING in {new}")
    for f in files:
        if f in missing:
            continue
        fn = compare_csv if f.suffix == ".csv" else compare_json
        verdict = fn(old / f, new / f, rtol)
        kind = verdict.split(" ")[0]
        counts[kind] = counts.get(kind, 0) + 1
        if verdict.startswith("DIFFERENT"):
            bad += 1
        print(f"{f}: {verdict}")
    print("summary:", ", ".join(f"{k} {v}" for k, v in sorted(counts.items())), f"missing {len(missing)}")
    return 1 if bad else 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    w = sub.add_parser("write")
    w.add_argument("out", type=Path)
    c = sub.add_parser("compare")
    c.add_argument("old", type=Path)
    c.add_argument("new", type=Path)
    c.add_argument("--rtol", type=float, default=1e-12)
    a = p.parse_args(argv)
    if a.cmd == "write":
        write(a.out)
        return 0
    return compare(a.old, a.new, a.rtol)


if __name__ == "__main__":
    sys.exit(main())
