"""Monte Carlo over starts and targets: the success rate and the distribution of the reach
metrics per controller, on the four-link arm of Table 2.3, one reach per Dask task.

Run: ``PYTHONPATH=. python benchmarks/arm_monte_carlo.py [--samples N] [--seed S]
[--full] [--local] [--workers N]``. Every controller gets the same (start, goal) pairs:
joint angles drawn uniformly, q1 in [40, 100] deg and q2..q4 in [20, 80] deg (bent,
regular postures), the goal posture's end point as the target of the task-space
controllers. A reach succeeds when it neither diverges nor stops outside the 2 %
distance band within the case's stop time. Prints, per controller, the success rate and
the median [10 %, 90 %] of straightness, main-bell peak fraction, movement end and
settling time over the successful reaches. Fast mode (2 ms samples, gains every 20 ms)
unless ``--full``.
"""

from __future__ import annotations

import argparse

import numpy as np

#: (label, shipped case, overrides): the chapter-2 and chapter-4 controllers
CONTROLLERS = (
    (
        "jt (set two)",
        "ch2_reach",
        ("controller.kind=jt", "controller.k=10", "controller.C=[1.0, 0.9, 0.8, 0.7]"),
    ),
    ("modified_jt w2=0.9", "ch2_reach", ("controller.w2=0.9", "controller.C=[1.0, 0.9, 0.8, 0.7]")),
    ("joint_pd", "ch4_pd", ()),
    ("icmar", "ch4_icmar", ()),
)
KEYS = ("straightness", "bell_peak_fraction", "movement_end", "settling_time")


def draw(samples: int, seed: int) -> list[tuple[list, list]]:
    """``samples`` pairs of (start, goal) joint angles in degrees."""
    rng = np.random.default_rng(seed)
    lo, hi = np.array([40.0, 20, 20, 20]), np.array([100.0, 80, 80, 80])
    return [
        (rng.uniform(lo, hi).round(3).tolist(), rng.uniform(lo, hi).round(3).tolist()) for _ in range(samples)
    ]


def run_one(label: str, name: str, overrides: tuple, q0: list, qg: list, fast: bool) -> dict:
    """Metrics of one reach (``ok`` False when it diverges or does not settle)."""
    from threadpoolctl import threadpool_limits

    from arm import PlanarArm
    from cosim.arm_case import DATA, FAST, load_case, run_case
    from cosim.errors import UserError

    sets = list(overrides) + [f"start.q0={q0!r}"]
    case = load_case(DATA / "arm" / f"{name}.toml", sets + (list(FAST) if fast else []))
    if case["controller"]["kind"] in ("joint_pd", "icmar", "idmar"):
        sets.append(f"target.q_d={qg!r}")
    else:
        a = case["arm"]
        x = PlanarArm(a["lengths"], a["masses"], a["inertias"]).forward_kinematics(np.radians(qg))
        sets.append(f"target.x_d={[float(v) for v in x]!r}")
    case = load_case(DATA / "arm" / f"{name}.toml", sets + (list(FAST) if fast else []))
    try:
        with threadpool_limits(1):
            _, _, s = run_case(case)
    except UserError as exc:
        return {"label": label, "ok": False, "why": str(exc)[:80]}
    ok = bool(np.isfinite(s["settling_time"]))
    return {"label": label, "ok": ok, **{k: s[k] for k in KEYS}}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--samples", type=int, default=12)
    p.add_argument("--seed", type=int, default=18)
    p.add_argument("--full", action="store_true")
    p.add_argument("--local", action="store_true", help="run in this process, without Dask")
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args()
    pairs = draw(args.samples, args.seed)
    jobs = [(lab, name, ov, q0, qg, not args.full) for lab, name, ov in CONTROLLERS for q0, qg in pairs]
    if args.local:
        rows = [run_one(*j) for j in jobs]
    else:
        from dask.distributed import Client, LocalCluster

        with (
            LocalCluster(
                n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None
            ) as cluster,
            Client(cluster) as client,
        ):
            rows = client.gather([client.submit(run_one, *j, pure=False) for j in jobs])
    print(f"{args.samples} (start, goal) pairs, seed {args.seed}")
    print(f"{'controller':20s} {'success':>8s} " + " ".join(f"{k:>24s}" for k in KEYS))
    for lab, _, _ in CONTROLLERS:
        mine = [r for r in rows if r["label"] == lab]
        good = [r for r in mine if r["ok"]]
        cells = []
        for k in KEYS:
            v = np.array([r[k] for r in good], dtype=float)
            cells.append(
                "-"
                if v.size == 0
                else f"{np.median(v):.3g} [{np.quantile(v, 0.1):.3g}, {np.quantile(v, 0.9):.3g}]"
            )
        print(f"{lab:20s} {len(good):>3d}/{len(mine):<4d} " + " ".join(f"{c:>24s}" for c in cells))


if __name__ == "__main__":
    main()
