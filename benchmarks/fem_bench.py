"""Benchmark of the FEM: time per transient step and per static solve, with DOF counts.

Run: ``PYTHONPATH=. python benchmarks/fem_bench.py``. Prints, for the default mesh and
one refinement, the DOFs, the time of one factorisation-reusing transient step (BDF2,
solid armature, with the per-step post-processing: force, energy, eddy loss), the time
of one linear static solve (assembly + sparse direct solve) and of a nonlinear (B-H)
static solve, the time of a moving-armature step (100 N pull-off: a new gap every step,
two coupling passes), and the ratios refined / default measured in this run.
"""

from __future__ import annotations

from _timing import best_of

from fem.build import MaterialSpec, build_problem
from fem.geometry import EcoreGeometry
from fem.mesh import MeshSpec
from fem.statics import solve_static
from fem.transient import run_transient


def _best(fn, repeat=3):
    return best_of(fn, repeat)


def measure(level: int) -> dict:
    spec = MeshSpec().refined(level)
    g = EcoreGeometry()
    P = build_problem(g, 870, MaterialSpec(armature="solid"), spec)
    n = 200
    t_run = _best(lambda: run_transient(P, lambda t: 12.0, 54.5, 500.0, 5e-4, n), 2)
    t_run1 = _best(lambda: run_transient(P, lambda t: 12.0, 54.5, 500.0, 5e-4, 1), 2)
    t_bare = _best(lambda: run_transient(P, lambda t: 12.0, 54.5, 500.0, 5e-4, n, force=False), 2)
    t_static = _best(lambda: solve_static(build_problem(g, 870, spec=spec), 0.0216))
    Pn = build_problem(g, 870, MaterialSpec(core_model="bh", armature_model="bh"), spec)
    t_nl = _best(lambda: solve_static(Pn, 0.22), 2)
    from fem.dynamics import run_moving

    pull = lambda t: 100.0  # noqa: E731
    t_mov = _best(
        lambda: run_moving(P, lambda t: 12.0, 54.5, 500.0, pull, 1.58, 2e-4, 100, initial="standby"), 2
    )
    t_mov1 = _best(
        lambda: run_moving(P, lambda t: 12.0, 54.5, 500.0, pull, 1.58, 2e-4, 1, initial="standby"), 2
    )
    return {
        "level": level,
        "dofs": P.ndof + 1,
        "elements": P.tm.mesh.t.shape[1],
        "moving_step_ms": (t_mov - t_mov1) / 99 * 1e3,
        "step_ms": (t_run - t_run1) / (n - 1) * 1e3,
        "step_noforce_ms": (t_bare - t_run1) / (n - 1) * 1e3,
        "setup_ms": t_run1 * 1e3,
        "static_ms": t_static * 1e3,
        "static_bh_ms": t_nl * 1e3,
    }


def main():
    rows = [measure(0), measure(1)]
    keys = list(rows[0])
    print("| " + " | ".join(keys) + " |")
    print("|" + "---|" * len(keys))
    for r in rows:
        print("| " + " | ".join(f"{r[k]:.3g}" if isinstance(r[k], float) else str(r[k]) for k in keys) + " |")
    a, b = rows
    print(
        f"ratios refined/default: dofs {b['dofs'] / a['dofs']:.2f}, moving step "
        f"{b['moving_step_ms'] / a['moving_step_ms']:.2f}, step "
        f"{b['step_ms'] / a['step_ms']:.2f}, static {b['static_ms'] / a['static_ms']:.2f}, "
        f"static B-H {b['static_bh_ms'] / a['static_bh_ms']:.2f}"
    )


if __name__ == "__main__":
    main()
