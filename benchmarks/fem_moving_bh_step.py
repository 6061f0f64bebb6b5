"""Cost of a moving-armature step with B-H materials against the linear moving step.

Run: ``PYTHONPATH=. nice python benchmarks/fem_moving_bh_step.py [--refine 0]``. On the
default mesh of the separation case (``data/fem/cases/separation.toml``, solid armature,
the 16 N load from t = 0 so that every timed step moves) it runs the linear moving step
(:func:`fem.dynamics.run_moving`: band/Schur solver) and the B-H moving step
(:func:`fem.dynamics_bh.run_moving_bh`: Newton, one sparse LU per iteration, both
materials on their B-H curves) and prints the steady time per step (from the end of
step 5 to the end of step 40, stamped by the progress callback inside one run), the
Newton iterations per step and the ratio B-H / linear, measured in one run.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from cosim.fem_case import build, load_case
from cosim.lumped.loads import load_function

N_STEPS, FIRST = 40, 5


def per_step(case, P):
    from fem.dynamics import run_moving

    stamps = []
    c, s = case["circuit"], case["solver"]
    res = run_moving(
        P,
        lambda t: c["V_sup"],
        case["coil"]["R_c"],
        c["Z_x"],
        load_function(case["load"])[0],
        case["coil"]["m"],
        s["step"],
        N_STEPS,
        hold_until=0.0,
        progress=lambda f: stamps.append(time.perf_counter()),
    )
    return (stamps[-1] - stamps[FIRST - 1]) / (N_STEPS - FIRST), res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--refine", type=int, default=0, help="mesh.refine of the default mesh")
    a = ap.parse_args()
    common = [
        "materials.armature=solid",
        "load.t_start=0.0",
        "solver.hold_until=0.0",
        f"mesh.refine={a.refine}",
    ]
    out = {}
    for label, extra in (("linear", []), ("B-H", ["materials.core_model=bh", "materials.armature_model=bh"])):
        case = load_case("data/fem/cases/separation.toml", common + extra)
        _, P = build(case)
        dt, res = per_step(case, P)
        it = res.columns.get("newton_it")
        out[label] = dt
        print(
            f"{label}: {P.ndof + 1} unknowns, {dt * 1e3:.2f} ms per step"
            + (
                f", Newton iterations per step (last pass) {np.mean(it[FIRST:]):.2f}, "
                f"LU per step {res.factorizations / N_STEPS:.2f}"
                if it is not None
                else ""
            )
            + f", x after {N_STEPS} steps {res.columns['x'][-1] * 1e6:.1f} um",
            flush=True,
        )
    print(f"ratio B-H / linear: {out['B-H'] / out['linear']:.1f}")


if __name__ == "__main__":
    main()
