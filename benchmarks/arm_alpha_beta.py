"""Sensitivity of ICMAR's speed profile to the attention rates alpha and beta (Fig 4.1
case), one reach per grid point on a local Dask cluster.

Run: ``PYTHONPATH=. python benchmarks/arm_alpha_beta.py [--full] [--local] [--workers N]
[--riccati time-varying]``. Prints one row per (alpha, beta): the main-bell and
whole-movement peak fractions (0.5 for a symmetric bell), the end of the main bell and of
the movement, the 2 % distance settling time, the number of speed peaks and the
straightness. Fast mode (2 ms samples, gains every 20 ms) unless ``--full``.
"""

from __future__ import annotations

import argparse
import itertools

ALPHA = (2.5, 5.0, 7.5)
BETA = (0.0, 5.0, 10.0)
KEYS = (
    "bell_peak_fraction",
    "peak_fraction",
    "bell_end",
    "movement_end",
    "settling_time",
    "n_peaks",
    "straightness",
)


def run_one(alpha: float, beta: float, fast: bool, riccati: str) -> dict:
    """Metrics of the shipped ICMAR reach with the given alpha (1/s) and beta (1/rad)."""
    from threadpoolctl import threadpool_limits

    from cosim.arm_case import DATA, FAST, load_case, run_case

    sets = [f"controller.alpha={alpha!r}", f"controller.beta={beta!r}", f"controller.riccati={riccati}"]
    case = load_case(DATA / "arm" / "ch4_icmar.toml", sets + (list(FAST) if fast else []))
    with threadpool_limits(1):  # one reach per worker process
        _, _, s = run_case(case)
    return {"alpha": alpha, "beta": beta, **{k: s[k] for k in KEYS}}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--full", action="store_true")
    p.add_argument("--local", action="store_true", help="run in this process, without Dask")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--riccati", default="frozen", choices=("frozen", "time-varying"))
    args = p.parse_args()
    grid = list(itertools.product(ALPHA, BETA))
    fast = not args.full
    if args.local:
        rows = [run_one(a, b, fast, args.riccati) for a, b in grid]
    else:
        from dask.distributed import Client, LocalCluster

        with (
            LocalCluster(
                n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None
            ) as cluster,
            Client(cluster) as client,
        ):
            futures = [client.submit(run_one, a, b, fast, args.riccati, pure=False) for a, b in grid]
            rows = client.gather(futures)
    print(f"{'alpha':>6s} {'beta':>6s} " + " ".join(f"{k[:14]:>14s}" for k in KEYS))
    for r in rows:
        print(f"{r['alpha']:6.2f} {r['beta']:6.2f} " + " ".join(f"{r[k]:14.4g}" for k in KEYS))


if __name__ == "__main__":
    main()
