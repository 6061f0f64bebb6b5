"""Cost of a moving-armature step with B-H materials against the linear moving step.

Run: ``PYTHONPATH=. nice python benchmarks/fem_moving_bh_step.py [--refine 0] [--repeat 3]
[--full] [--long 300]``. On the default mesh of the separation case (``data/fem/cases/separation.toml``,
solid armature, the 16 N load from t = 0 so that every timed step moves) it runs, in one
process and alternating (``--repeat`` rounds, so that a change of the machine's load hits
both alike):

* the linear moving step (:func:`fem.dynamics.run_moving`: band/Schur solver);
* the B-H moving step (:func:`fem.dynamics_bh.run_moving_bh`, both materials on their B-H
  curves) with the frozen-tangent iteration on the band solver (``newton="chord"``,
  :class:`fem.band_chord.BandChord`), and with ``--full`` also the exact-Jacobian Newton
  with one sparse LU per iteration (``newton="full"``, the loop before).

A step's time is its steady cost: the median of the step durations from step 5 to step 40,
stamped by the progress callback inside one run (the static start and the first
factorisations excluded) in CPU time of the process (``time.process_time``, BLAS on one
thread: on a loaded machine wall time inflates a long step, preempted several times, far
more than a short one); per variant the smallest median over the rounds. It prints
those, the Newton iterations per step (last pass and all passes), the tangents taken
(sparse LUs), the load average before and after, and the ratio B-H / linear. With
``--long N`` it also runs both for ``N`` steps (the armature moving millimetres, the
tangent re-taken as the field changes) and prints the mean CPU time per step from the end
of step 1, re-taken tangents included.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from cosim.fem_case import build, load_case
from cosim.lock_params import load_params
from cosim.lumped.loads import load_function

N_STEPS, FIRST = 40, 5


def per_step(case, P, n_steps=N_STEPS, mean=False, **kw):
    """``(median step time in s, result)`` of one moving run of ``n_steps`` steps (with
    ``mean``: the mean from the end of step 1, re-taken tangents included)."""
    from fem.dynamics import run_moving
    from fem.dynamics_bh import run_moving_bh

    stamps: list = []
    c, s = case["circuit"], case["solver"]
    args = (
        P,
        lambda t: c["V_sup"],
        case["coil"]["R_c"],
        c["Z_x"],
        load_function(load_params(case["load"]))[0],
        case["coil"]["m"],
        s["step"],
        n_steps,
    )

    def stamp(frac):
        if not stamps or frac > stamps[-1][0]:  # the loop's closing report repeats 1.0
            stamps.append((frac, time.process_time()))

    fn = run_moving_bh if kw else run_moving
    res = fn(*args, hold_until=0.0, progress=stamp, **kw)
    f, t = np.array(stamps).T
    if mean:  # progress reports are throttled (at most 200 a run): steps from fractions
        return (t[-1] - t[0]) / ((f[-1] - f[0]) * n_steps), res
    assert np.allclose(np.diff(f), 1.0 / n_steps)  # a report per step
    return float(np.median(np.diff(t[FIRST - 1 :]))), res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--refine", type=int, default=0, help="mesh.refine of the default mesh")
    ap.add_argument("--repeat", type=int, default=3, help="alternating rounds")
    ap.add_argument("--full", action="store_true", help="also the exact-Jacobian Newton loop")
    ap.add_argument("--long", type=int, default=0, help="also a run of this many steps (mean cost)")
    a = ap.parse_args()
    common = [
        "materials.armature=solid",
        "load.t_start=0.0",
        "solver.hold_until=0.0",
        f"mesh.refine={a.refine}",
    ]
    bh = ["materials.core_model=bh", "materials.armature_model=bh"]
    lin_case = load_case("data/fem/cases/separation.toml", common)
    bh_case = load_case("data/fem/cases/separation.toml", common + bh)
    P_lin, P_bh = build(lin_case)[1], build(bh_case)[1]
    variants = {"linear": (lin_case, P_lin, {}), "B-H chord": (bh_case, P_bh, {"newton": "chord"})}
    if a.full:
        variants["B-H full Newton"] = (bh_case, P_bh, {"newton": "full"})
    load0 = os.getloadavg()
    best: dict = {}
    for _ in range(a.repeat):
        for label, (case, P, kw) in variants.items():
            dt, res = per_step(case, P, **kw)
            if label not in best or dt < best[label][0]:
                best[label] = (dt, res)
    print(f"load average before {load0[0]:.1f}, after {os.getloadavg()[0]:.1f} (2 cores)")
    for label, (dt, res) in best.items():
        it = res.columns.get("newton_it")
        extra = ""
        if it is not None:
            allp = np.asarray(res.step_iterations[FIRST:], float)
            extra = (
                f", Newton iterations per step {np.mean(it[FIRST + 1 :]):.2f} (last pass), "
                f"{allp.mean():.2f} (all passes), tangents (sparse LUs) per step "
                f"{res.factorizations / N_STEPS:.2f}"
            )
        print(
            f"{label}: {P_lin.ndof + 1} unknowns, {dt * 1e3:.2f} ms per step{extra}, "
            f"x after {N_STEPS} steps {res.columns['x'][-1] * 1e6:.3f} um",
            flush=True,
        )
    lin = best["linear"][0]
    for label in best:
        if label != "linear":
            print(f"ratio {label} / linear: {best[label][0] / lin:.2f}")
    if a.long:
        _long(a.long, variants)


def _long(n: int, variants: dict) -> None:
    """Mean step cost of an ``n``-step separation (the tangent re-taken as the field
    changes: its factorisations included), linear and B-H chord, one run each."""
    out = {}
    for label in ("linear", "B-H chord"):
        case, P, kw = variants[label]
        out[label] = per_step(case, P, n_steps=n, mean=True, **kw)
    res = out["B-H chord"][1]
    print(
        f"{n} steps (x from {res.columns['x'][0] * 1e6:.0f} to {res.columns['x'][-1] * 1e6:.0f} um): "
        f"linear {out['linear'][0] * 1e3:.2f} ms, B-H chord {out['B-H chord'][0] * 1e3:.2f} ms per step "
        f"(mean from step 1: {res.factorizations} tangents, {np.mean(res.step_iterations):.2f} iterations "
        f"per step), ratio {out['B-H chord'][0] / out['linear'][0]:.2f}"
    )


if __name__ == "__main__":
    main()
