"""Wall time of `selfsense run` (FMU co-simulation) against `selfsense reference`
(monolithic scipy model) on the UL 1034 35 in scenario, measured in one run.

    PYTHONPATH=. python benchmarks/cosim_run_vs_reference.py [--repeat 3]

Prints the best of ``repeat`` wall times of each engine (FMUs built beforehand, not
timed; the co-simulation time includes extracting and instantiating the four FMUs) and
the ratio run / reference, for both couplings. Not a test.
"""

from __future__ import annotations

import argparse
import tempfile
import time

from cosim.master import cosimulate
from cosim.reference import simulate
from cosim.scenario import load_scenario
from cosim.thesis_data import DATA
from fmus.build import build_all, describe


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    path = DATA / "scenarios" / "ul1034_35in.toml"
    with tempfile.TemporaryDirectory() as d:
        fmus = build_all(d)
        sc = load_scenario(path)
        t_ref = best(lambda: simulate(sc), args.repeat)
        print(f"machine: {describe()}")
        print(f"scenario: {path.name}, stop_time {sc['run']['stop_time']} s, step {sc['cosim']['step']} s")
        print(f"reference (Radau, rtol 1e-10): {t_ref:.3f} s")
        for coupling in ("gauss-seidel", "jacobi"):
            s2 = load_scenario(path, [f"cosim.coupling={coupling}"])
            t_run = best(lambda s2=s2: cosimulate(s2, fmus), args.repeat)
            print(f"run ({coupling:12s}):          {t_run:.3f} s   ratio run/reference = {t_run / t_ref:.2f}")


if __name__ == "__main__":
    main()
