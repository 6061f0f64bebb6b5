"""Compare the controllers of the thesis's future work (section 4.3) with chapter 3's on
the same arm, start and target: simple JT, active JT, progressive recruitment, and the
task-space minimally-attended regulator on the abridged and on the full arm.

Run: ``PYTHONPATH=. python benchmarks/arm_future.py [--fast]``. Prints one row per
controller with the metrics of :mod:`arm.metrics` and the wall time of the run.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from cosim.arm_case import DATA, FAST, build, load_case, run_case

CASES = ("ch3_simple", "ch3_active", "future_recruiting", "future_task_icmar", "future_task_icmar_full")
KEYS = (
    "straightness",
    "peak_to_mean",
    "accel_decel_ratio",
    "bell_peak_fraction",
    "n_peaks",
    "movement_end",
    "settling_time",
    "log_dimensionless_jerk",
    "final_error",
)


def main(fast: bool) -> None:
    print(f"{'case':24s} " + " ".join(f"{k[:12]:>12s}" for k in KEYS) + f" {'wall_s':>8s}")
    for name in CASES:
        case = load_case(DATA / "arm" / f"{name}.toml", list(FAST) if fast else [])
        t0 = time.perf_counter()
        _, _, s = run_case(case)
        wall = time.perf_counter() - t0
        print(f"{name:24s} " + " ".join(f"{s[k]:12.4g}" for k in KEYS) + f" {wall:8.2f}")
    # cost of one gain update of the two minimally-attended regulators (Riccati size)
    for name in ("future_task_icmar", "future_task_icmar_full"):
        arm, ctrl, q0, _, _ = build(load_case(DATA / "arm" / f"{name}.toml"))
        qd, a = np.zeros(arm.n), np.zeros(ctrl.n_aux)
        ctrl.update(0.0, q0, qd, a)
        best = np.inf
        for _ in range(7):  # best of 7 batches: the machine is shared
            t0 = time.perf_counter()
            for _ in range(20):
                ctrl.G = None  # a cold Riccati solve each time
                ctrl.update(0.0, q0, qd, a)
            best = min(best, (time.perf_counter() - t0) / 20)
        print(f"{name}: Riccati state size {3 * ctrl.n_aux}, {best * 1e3:.2f} ms per cold gain update")


if __name__ == "__main__":
    main("--fast" in sys.argv)
