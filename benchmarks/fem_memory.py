"""Peak memory of a FEM transient against its mesh size, up to the 155k-node mesh, and
the largest mesh a 24 GiB machine runs (extrapolated).

    PYTHONPATH=. nice python benchmarks/fem_memory.py [--steps 3] [--refine 0 1 2 3]

Each size runs in a fresh subprocess: ``data/fem/cases/default.toml`` (solid armature,
linear, armature fixed) at ``mesh.refine`` 0..3 (5,301 .. 155,530 nodes), ``--steps``
BDF2 steps of 0.5 ms after the static stand-by solve, field snapshots every step. The
child reports its peak resident set (``resource.getrusage(RUSAGE_SELF).ru_maxrss``),
its resident set after the imports, before the mesh (the interpreter, numpy, scipy,
scikit-fem), and the wall time. The memory the case adds, ``peak - base``, is fitted
as ``a n^b`` over the largest sizes (sparse LU fill of a 2-D mesh grows a little
faster than ``n``) and solved for ``base + a n^b = usable``, with ``usable = 24 GiB -
2 GiB`` left to the system: an extrapolation, printed as such. Peak memory of a long
run grows further by one field snapshot per ``solver.snapshot_interval`` (each a few
doubles per node and element).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import time

CASE = "data/fem/cases/default.toml"
GIB = 1024**3


def _rss_now() -> int:
    """Resident set now, bytes (Linux /proc; 0 elsewhere)."""
    try:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except OSError:
        return 0


def child(refine: int, steps: int) -> None:
    """Run one size and print its figures as JSON."""
    import fem.transient  # noqa: F401  (the imports count in the base)
    from cosim.fem_case import load_case, simulate

    base = _rss_now()
    h = 5e-4
    over = [
        f"mesh.refine={refine}",
        "mesh.h_skin=1e-4",  # the recorded sizes: the case's earlier skin grading
        "mesh.max_nodes=250000",
        f"run.stop_time={steps * h!r}",
        f"run.output_interval={h!r}",
        f"solver.step={h!r}",
        f"solver.snapshot_interval={h!r}",
    ]
    t0 = time.perf_counter()
    fr = simulate(load_case(CASE, over))
    wall = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * (1 if sys.platform == "darwin" else 1024)
    print(
        json.dumps(
            {
                "refine": refine,
                "nodes": int(fr.P.tm.mesh.p.shape[1]),
                "ndof": int(fr.P.ndof + 1),
                "steps": int(fr.res.time.size - 1),
                "base": base,
                "peak": peak,
                "wall": wall,
                "per_step": fr.wall / max(fr.res.time.size - 1, 1),
            }
        )
    )


def fit(rows: list[dict]) -> tuple[float, float]:
    """``a, b`` of ``peak - base = a n^b`` through the two largest sizes."""
    (n1, m1), (n2, m2) = [(r["nodes"], r["peak"] - r["base"]) for r in rows[-2:]]
    b = math.log(m2 / m1) / math.log(n2 / n1)
    return m2 / n2**b, b


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=3)
    ap.add_argument("--refine", type=int, nargs="+", default=[0, 1, 2, 3])
    ap.add_argument("--child", type=int, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child is not None:
        child(args.child, args.steps)
        return 0
    rows = []
    print(f"# {CASE}, solid armature, linear, fixed; {args.steps} steps of 0.5 ms; one subprocess per size")
    print(f"# load average {' '.join(f'{x:.2f}' for x in os.getloadavg())} (2 cores, shared)")
    print(
        f"{'refine':>6s} {'nodes':>8s} {'base MiB':>9s} {'peak MiB':>9s} {'added MiB':>10s} "
        f"{'B/node':>7s} {'wall s':>7s} {'s/step':>7s}"
    )
    for r in args.refine:
        cmd = [sys.executable, __file__, "--child", str(r), "--steps", str(args.steps)]
        res = subprocess.run(cmd, capture_output=True, text=True, check=True)
        row = json.loads(res.stdout.strip().splitlines()[-1])
        rows.append(row)
        added = row["peak"] - row["base"]
        print(
            f"{r:6d} {row['nodes']:8d} {row['base'] / 2**20:9.0f} {row['peak'] / 2**20:9.0f} "
            f"{added / 2**20:10.0f} {added / row['nodes']:7.0f} {row['wall']:7.1f} {row['per_step']:7.2f}"
        )
    if len(rows) >= 2:
        a, b = fit(rows)
        usable = 24 * GIB - 2 * GIB
        n_max = ((usable - rows[-1]["base"]) / a) ** (1 / b)
        print(f"fit over the two largest: added memory = {a:.3g} B x n^{b:.3f}")
        print(
            f"largest mesh on a 24 GiB machine (22 GiB usable), extrapolated: "
            f"about {n_max / 1e6:.1f} M nodes "
            f"({n_max / rows[-1]['nodes']:.0f}x the {rows[-1]['nodes']:,}-node mesh)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
