"""An estimate of a FEM run's time before it starts, from one factorisation and one
triangular solve of the case's own stiffness matrix, timed on this machine.

The step costs are the ones measured by ``benchmarks/fem_step_cost.py`` (14k nodes, one
run): a fixed-armature step is about 1.3 triangular solves with the stored factors, a
moving one about 1.4 (its sparse solve covers the armature side only: 1.1-1.5 solves at
14k nodes, 1.3-1.6 at 5k), a B-H step a few Newton iterations each with an assembly and
a factorisation. The estimate is meant to tell seconds from hours, not to be exact.

The same timings estimate the FEM work of other commands before it starts: a whole run
with its mesh and assembly (:func:`transient_seconds`; ``validate --rerun``), a static
table from one opening's mesh and one static solve (:func:`static_table_seconds`;
``calibrate FEM_CASE``).
"""

from __future__ import annotations

import statistics
import time

__all__ = [
    "estimate_seconds",
    "estimate_line",
    "timings",
    "steps_seconds",
    "band_unknowns",
    "transient_seconds",
    "case_timings",
    "static_table_seconds",
]

#: triangular solves per step by kind of run (benchmarks/fem_step_cost.py)
SOLVES_PER_STEP = {"fixed": 1.3, "moving": 1.4}
#: factorisations per step of a B-H run (Newton iterations, none reused)
BH_FACTORISATIONS_PER_STEP = 4.0


def _kind(case: dict) -> str:
    return "moving" if case["solver"]["motion"] or case["circuit"]["suppression"] != "none" else "fixed"


def timings(P) -> tuple[float, float]:
    """``(t_lu, t_solve)``: one factorisation and one triangular solve (the median of five)
    of ``P``'s free stiffness, timed (s).

    Parameters
    ----------
    P : fem.assembly.Problem
        An assembled problem.
    """
    from scipy.sparse.linalg import splu

    K = P.stiffness().tocsr()[P.free][:, P.free].tocsc()
    t0 = time.perf_counter()
    lu = splu(K)
    t_lu = time.perf_counter() - t0
    b = K @ (1.0 + 0.0 * K.diagonal())
    laps = []
    for _ in range(5):  # a solve takes milliseconds: one preemption on a loaded machine is 10x
        t0 = time.perf_counter()
        lu.solve(b)
        laps.append(time.perf_counter() - t0)
    return t_lu, statistics.median(laps)


def band_unknowns(case: dict, P) -> int:
    """Unknowns of the moving armature's gap band (0 for a fixed armature or B-H
    materials): the set-up of each band solver costs one solve per band unknown
    (:class:`fem.motion.BandSolver`).

    Parameters
    ----------
    case : dict
        A checked FEM case.
    P : fem.assembly.Problem
        The case's assembled problem.
    """
    if _kind(case) != "moving" or P.nonlinear:  # B-H: its estimate counts factorisations
        return 0
    from fem.motion import GapBand

    return int(GapBand(P).unknowns(P).size)


def steps_seconds(case: dict, t_lu: float, t_solve: float, n_band: int = 0) -> tuple[float, int]:
    """``(seconds, steps)`` of the case's time loop from the timed factorisation and solve
    of its stiffness (:func:`timings`) and the measured step costs.

    Parameters
    ----------
    case : dict
        A checked FEM case (:func:`cosim.fem_case.load_case`).
    t_lu, t_solve : float
        One factorisation and one triangular solve (s).
    n_band : int
        Gap-band unknowns (:func:`band_unknowns`): a moving run sets up a band solver per
        scheme coefficient (the implicit-Euler start, BDF2, one more after an activation),
        each a factorisation and one solve per band unknown.
    """
    steps = int(round(case["run"]["stop_time"] / case["solver"]["step"]))
    bh = "bh" in (case["materials"]["core_model"], case["materials"]["armature_model"])
    per_step = BH_FACTORISATIONS_PER_STEP * t_lu if bh else SOLVES_PER_STEP[_kind(case)] * t_solve
    solvers = 2 + (case["solver"]["t_activate"] >= 0)
    setup = solvers * (t_lu + n_band * t_solve) if n_band else 0.0
    return 4 * t_lu + setup + steps * per_step, steps


def estimate_seconds(case: dict, P) -> tuple[float, int]:
    """``(seconds, steps)`` of the case's time loop on the assembled problem ``P``.

    Parameters
    ----------
    case : dict
        A checked FEM case (:func:`cosim.fem_case.load_case`).
    P : fem.assembly.Problem
        The case's assembled problem.
    """
    return steps_seconds(case, *timings(P), band_unknowns(case, P))


def case_timings(case: dict) -> tuple[float, float, float, int]:
    """``(t_build, t_lu, t_solve, n_band)`` of ``case``: its mesh and assembly, one
    factorisation and one solve of its stiffness timed (s), and its gap-band unknowns;
    ``t_build + steps_seconds(case, t_lu, t_solve, n_band)`` is a whole run.

    Parameters
    ----------
    case : dict
        A checked FEM case.
    """
    from .fem_case import build

    t0 = time.perf_counter()
    _, P = build(case)
    t_build = time.perf_counter() - t0
    return (t_build, *timings(P), band_unknowns(case, P))


def transient_seconds(case: dict) -> tuple[float, int]:
    """``(seconds, steps)`` of a whole FEM run of ``case``: its mesh and assembly timed
    (done here once, as the run does) plus its time loop (:func:`steps_seconds`).

    Parameters
    ----------
    case : dict
        A checked FEM case.
    """
    t_build, *rest = case_timings(case)
    seconds, steps = steps_seconds(case, *rest)
    return t_build + seconds, steps


def static_table_seconds(case: dict, openings, currents) -> float:
    """Seconds of a static table (:func:`fem.tables.static_tables`) of ``case`` on the
    grid: one mesh per opening and one static solve per nonzero current, from the first
    opening's mesh and assembly and its solve at the largest current, timed.

    Parameters
    ----------
    case : dict
        A checked FEM case.
    openings, currents : sequence of float
        The grid (m, A; currents from 0).
    """
    from dataclasses import replace

    from fem.assembly import make_problem
    from fem.mesh import build_mesh
    from fem.statics import solve_static

    from .fem_case import to_fem

    fi = to_fem(case)
    t0 = time.perf_counter()
    mesh = build_mesh(replace(fi.geometry, x=float(openings[0])), fi.mesh)
    P = make_problem(mesh, fi.N, fi.core, fi.armature)
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    solve_static(P, float(currents[-1]))
    t_solve = time.perf_counter() - t0
    return len(openings) * (t_build + (len(currents) - 1) * t_solve)


def estimate_line(case: dict, P) -> str:
    """One line for stderr: the run's size and its estimated time.

    Parameters
    ----------
    case : dict
        A checked FEM case.
    P : fem.assembly.Problem
        The case's assembled problem.
    """
    seconds, steps = estimate_seconds(case, P)
    return (
        f"fem run: {P.ndof + 1} unknowns, {steps} steps ({_kind(case)} armature); "
        f"about {seconds:.2g} s (one factorisation and one solve timed)"
    )
