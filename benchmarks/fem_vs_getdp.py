"""The project's FEM against GetDP on the same case and the identical mesh: per-step cost
and the agreement of i and psi, side by side in one run.

    PYTHONPATH=. nice python benchmarks/fem_vs_getdp.py [--refine 1] [--steps 40]

Case: ``data/fem/cases/default.toml`` (solid armature, linear materials, armature fixed
at contact, switch-on from zero at 12 V through Z_x), implicit Euler (``solver.scheme =
"euler"``: GetDP's ``TimeLoopTheta`` with theta = 1 is the same scheme) with steps of
0.5 ms, ``mesh.refine`` 1 (14,168 nodes). The GetDP model (:mod:`fem.getdp`) is written
from the case's dimensions, materials and circuit, on the project's mesh written as
Gmsh MSH 2.2. Per-step cost is ``(wall(n2) - wall(n1)) / (n2 - n1)`` of two runs of
``n1 = 5`` and ``n2 = --steps`` steps, so set-up, assembly and the first factorisation
cancel: the project's stepping loop (``FemRun.wall``), GetDP's ``-solve`` with its
factorisation reused (``GenerateSeparate`` + ``Update`` + ``SolveAgain``) and without
(``Generate`` + ``Solve`` every step). Agreement: the largest difference of ``i`` and
``psi`` over all steps, relative to their largest magnitude. Skips (exit 0) without
``getdp`` (Debian: ``apt-get install getdp``). The machine may be shared: the load
average is printed.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from cosim.fem_case import build, load_case, simulate
from cosim.thesis_data import DATA
from fem.getdp import getdp_available, run_getdp, write_msh2, write_pro

CASE = DATA / "fem" / "cases" / "default.toml"
H = 5e-4


def project(refine: int, n: int):
    """The project's run of ``n`` steps: (FemRun, case, CPU time of the stepping, s)."""
    over = [
        f"mesh.refine={refine}",
        "mesh.h_skin=1e-4",  # the case's earlier skin grading: 14,168 nodes at refine 1
        "solver.scheme=euler",
        "solver.tolerance=0",  # fixed steps: the scheme GetDP runs
        f"run.stop_time={n * H!r}",
        f"run.output_interval={H!r}",
    ]
    case = load_case(CASE, over)
    _, P = build(case)
    c0 = time.process_time()
    fr = simulate(case, P=P)
    return fr, case, time.process_time() - c0


def per_step(runs: dict, n1: int, n2: int) -> tuple[float, float]:
    """(wall, CPU) per step, s, from the best of the repeated runs of ``n1`` and ``n2``
    steps: ``(best(n2) - best(n1)) / (n2 - n1)``, so set-up and the first
    factorisation cancel."""
    w = {n: min(r[0] for r in runs[n]) for n in (n1, n2)}
    c = {n: min(r[1] for r in runs[n]) for n in (n1, n2)}
    return (w[n2] - w[n1]) / (n2 - n1), (c[n2] - c[n1]) / (n2 - n1)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--refine", type=int, default=1)
    ap.add_argument("--steps", type=int, default=200, help="steps of the long runs (reused factors)")
    ap.add_argument("--steps-assembled", type=int, default=40, help="steps of GetDP's assembling loop")
    ap.add_argument("--repeat", type=int, default=3, help="interleaved repetitions; the best is used")
    args = ap.parse_args(argv)
    if not getdp_available():
        print("getdp is not installed (Debian: apt-get install getdp): skipped")
        return 0
    n1, n2, n2a = 5, args.steps, args.steps_assembled
    fr2, case, _ = project(args.refine, n2)
    P = fr2.P
    loops = {"project": {n1: [], n2: []}, "reused": {n1: [], n2: []}, "assembled": {n1: [], n2a: []}}
    last = {}
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        msh = write_msh2(P.tm, d / "lock.msh")
        R = case["coil"]["R_c"] + case["circuit"]["Z_x"]
        pro = write_pro(
            d / "lock.pro", P.materials, P.N, P.tm.geometry.coil_area, P.k, R, case["circuit"]["V_sup"]
        )
        for _ in range(args.repeat):
            for n in (n1, n2):
                fr, _, cpu = project(args.refine, n)
                loops["project"][n].append((fr.wall, cpu))
                g = run_getdp(pro, msh, H, n, True)
                loops["reused"][n].append((g.wall, g.cpu))
                last["reused", n] = g
            for n in (n1, n2a):
                g = run_getdp(pro, msh, H, n, False)
                loops["assembled"][n].append((g.wall, g.cpu))
                last["assembled", n] = g
    c = fr2.res.columns
    nodes = P.tm.mesh.p.shape[1]
    per = {
        "project": per_step(loops["project"], n1, n2),
        "GetDP, factors reused": per_step(loops["reused"], n1, n2),
        "GetDP, assemble + solve": per_step(loops["assembled"], n1, n2a),
    }
    print(f"# {CASE.name}: solid armature, linear, fixed; implicit Euler, {H * 1e3} ms steps")
    print(f"# mesh refine {args.refine}: {nodes:,} nodes (the same MSH for both); steps {n1} and {n2}")
    print(f"# ({n2a} for GetDP's assembling loop), best of {args.repeat} interleaved runs each")
    print(f"# load average {' '.join(f'{x:.2f}' for x in os.getloadavg())} (2 cores, shared)")
    print(f"{'':26s} {'wall ms/step':>12s} {'CPU ms/step':>12s}")
    for name, (w, cpu) in per.items():
        print(f"{name:26s} {w * 1e3:12.3f} {cpu * 1e3:12.3f}")
    (wp, cp), (wg, cg) = per["project"], per["GetDP, factors reused"]
    print(f"GetDP (reused) / project: wall {wg / wp:.2f}x, CPU {cg / cp:.2f}x")
    for name, n in (("reused", n2), ("assembled", n2a)):
        run = last[name, n]
        di = np.abs(run.i - c["i"][1 : n + 1]).max() / np.abs(c["i"][: n + 1]).max()
        dp = np.abs(run.psi - c["psi"][1 : n + 1]).max() / np.abs(c["psi"][: n + 1]).max()
        print(f"agreement with GetDP ({name}, {n} steps): i {di:.2e}, psi {dp:.2e} (max diff / max)")
    g = last["reused", n2]
    print(
        f"at t = {n2 * H * 1e3:.1f} ms: project i = {c['i'][-1]:.9e} A, psi = {c['psi'][-1]:.9e} Wb; "
        f"GetDP i = {g.i[-1]:.9e} A, psi = {g.psi[-1]:.9e} Wb"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
