"""Cost of a moving-armature step: Schur update on the gap band vs refactor every step.

Run: ``PYTHONPATH=. python benchmarks/fem_moving_step.py [--refine 1] [--profile]``. On the default
mesh of the separation case (solid armature) it measures, in one run:

* ``solve``: one solve with an existing sparse LU of the whole field-circuit system
  (the cost of a fixed-armature step's linear algebra);
* ``schur``: one solve at a new gap with :class:`fem.motion.BandSolver` as
  :func:`fem.dynamics.run_moving` sets it up (the band's Schur complement factorised in
  its modes along X on its two boundary rows, :mod:`fem.band_modes`; one sparse solve and
  the recovery of the whole field);
* ``refactor``: ``splu`` of the whole system at the new gap + its solve (the baseline);
* ``fixed step``: a fixed-armature step of :func:`fem.transient.run_transient` (one
  solve with the stored LU + force + post-processing);
* ``step_schur`` / ``step_refactor``: a whole moving step of :func:`fem.dynamics.run_moving`
  (two coupling passes: two new gaps, force and post-processing), with the Schur update
  and with the solver replaced by refactor-every-solve;

and prints the times and the ratios to ``solve``. A step's time is its steady cost: each
of the steps 3 to 60 stamped by the progress callback, its minimum over repeated runs,
averaged over the steps (the one-off set-up, including the factorisations of the Euler
start step and of BDF2, excluded); the baseline solve is re-timed between the runs and
its minimum taken, so that on a shared machine both minima see the same load.
``--profile`` adds the time of each part of a moving step inside the loop (:func:`profile`).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from _timing import best_of


def _best(fn, repeat=5):
    return best_of(fn, repeat)


class Refactor:
    """Drop-in for BandSolver that factorises the whole system for every gap: its "band
    solution" is the whole solution."""

    def __init__(self, S_fixed, S1, S2, band, grid=None, rhs_rows=None):
        self.S0, self.S1, self.S2 = S_fixed.tocsc(), S1.tocsc(), S2.tocsc()
        self._cache = (None, None)

    def prepare(self, b):
        return None

    def band_solution(self, s, b, y):
        from scipy.sparse.linalg import splu

        if self._cache[0] != s:
            self._cache = (s, splu((self.S0 + s * self.S1 + self.S2 / s).tocsc()))
        return self._cache[1].solve(b)

    def recover(self, y, u, idx=None):
        return u if idx is None else u[idx]

    def functional(self, w, y, u):
        return float(w @ u)

    def rows(self, idx):
        return None

    def quadratic(self, Q):
        return lambda y, u: float(u @ (Q @ u))

    def solve(self, s, b, y=None):
        return self.band_solution(s, b, y)

    def solve_at(self, s, b, y, idx):
        return self.band_solution(s, b, y)[idx]


#: the parts of a moving step timed by ``--profile`` (class, method, label)
PARTS = (
    ("fem.motion:BandSolver", "prepare", "sparse solve S_OO^-1 b_O (prepare)"),
    ("fem.motion:BandSolver", "_factor", "dense Cholesky of the band Schur complement"),
    ("fem.motion:BandSolver", "_csolve", "dense triangular solves on the band"),
    ("fem.motion:BandSolver", "band_solution", "band solution (factor + solves + Neumann)"),
    ("fem.motion:BandQuadratic", "__call__", "force: quadratic forms of the band solution"),
    ("fem.motion:BandSolver", "recover", "recovery of the conductors' unknowns"),
    ("fem.motion:BandSolver", "functional", "flux linkage functional"),
    ("fem.dynamics:_BandStep", "rhs", "history and right-hand side"),
    ("fem.dynamics:_BandStep", "attempt", "whole field-circuit step (both passes)"),
    ("fem.dynamics:_BandStep", "row", "outputs of the step"),
    ("fem.timeloop:StepLog", "record", "recording the row"),
)


def profile(run, n: int, repeat: int) -> dict:
    """Time of each of :data:`PARTS` inside the steps of ``run(progress)`` (s per step):
    per step its minimum over ``repeat`` runs, averaged over the steps 3 to ``n`` (as the
    step times of ``main``). The wrappers add about 1 us per call."""
    import importlib
    from collections import defaultdict

    acc: dict = defaultdict(float)
    saved = []
    for where, name, label in PARTS:
        mod, cls = where.split(":")
        owner = getattr(importlib.import_module(mod), cls)
        f = owner.__dict__[name]

        def timed(*args, _f=f, _label=label, **kw):
            t = time.perf_counter()
            out = _f(*args, **kw)
            acc[_label] += time.perf_counter() - t
            return out

        saved.append((owner, name, f))
        setattr(owner, name, timed)
    best: dict = defaultdict(lambda: np.full(n + 1, np.inf))
    try:
        for _ in range(repeat):
            last = [time.perf_counter(), {}]

            def stamp(frac, last=last):
                j, now, a = round(frac * n), time.perf_counter(), dict(acc)
                if j >= 3:
                    best["step"][j] = min(best["step"][j], now - last[0])
                    for k, v in a.items():
                        best[k][j] = min(best[k][j], v - last[1].get(k, 0.0))
                last[0], last[1] = time.perf_counter(), dict(acc)

            run(stamp)
    finally:
        for owner, name, f in saved:
            setattr(owner, name, f)
    return {k: float(v[3:].mean()) for k, v in best.items()}


def main(argv=None):
    import scipy.sparse as sp
    from scipy.sparse.linalg import splu

    import fem.dynamics as dyn
    from cosim.fem_case import build, drive, load_case
    from cosim.gallery import fem as _fem
    from fem.motion import BandSolver, GapBand, single_thread_blas

    ap = argparse.ArgumentParser()
    ap.add_argument("--refine", type=int, default=0)
    ap.add_argument("--profile", action="store_true", help="also time the parts of a moving step")
    a = ap.parse_args(argv)
    case = load_case(_fem.CASE, ("materials.armature=solid", f"mesh.refine={a.refine}"))
    fi, P = build(case)
    band = GapBand(P)
    f = P.free
    nf = f.size
    bu = band.unknowns(P)
    h, R = 2e-4, 554.5

    def ext(K, r=0.0):
        return sp.bmat([[K[f][:, f], None], [None, sp.csr_matrix([[r]])]], format="csr")

    Mx = sp.bmat([[P.M[f][:, f], None], [sp.csr_matrix(P.k * P.c[f][None, :]), None]], format="csr")
    Mx.resize((nf + 1, nf + 1))
    coup = sp.lil_matrix((nf + 1, nf + 1))
    coup[:nf, nf] = -P.c[f][:, None]
    S0 = (1.5 / h * Mx + ext(band.K_fixed, R) + coup.tocsr()).tocsr()
    K1, K2 = ext(band.Kxx), ext(band.Kyy)
    b = np.random.default_rng(0).standard_normal(nf + 1)
    s_vals = iter(np.linspace(1.01, 30.0, 10000))
    with single_thread_blas():
        S13 = (S0 + 1.3 * K1 + K2 / 1.3).tocsc()
        lu = splu(S13)  # as fem.timestep (COLAMD)
        t_colamd = _best(lambda: lu.solve(b), 20)
        lu_m = splu(S13, permc_spec="MMD_AT_PLUS_A")  # as BandSolver's LU
        t_mmd = _best(lambda: lu_m.solve(b), 20)
        t_solve = min(t_colamd, t_mmd)  # the faster: a strict baseline
        bs = BandSolver(S0, K1, K2, bu, grid=band.grid(P))  # as run_moving
        t_schur = _best(lambda: bs.solve(next(s_vals), b), 20)
        t_ref = _best(lambda: splu((S0 + (s := next(s_vals)) * K1 + K2 / s).tocsc()).solve(b), 5)
        u1 = bs.solve(2.0, b)
        u2 = splu((S0 + 2.0 * K1 + K2 / 2.0).tocsc()).solve(b)
    err = float(np.max(abs(u1 - u2)) / np.max(abs(u2)))

    V_th, R_th = drive(case)
    F = lambda t: 100.0  # noqa: E731  (pull-off)
    n = 60
    t_solve_min = [t_solve]

    def per_step(fn, repeat):
        """Steady cost of a step: each step's time (from one progress stamp to the next,
        steps 3 to n, so that the one-off work, the static start and the factorisations
        of the Euler start step and of BDF2, is not counted), its minimum over ``repeat``
        runs (the least disturbed: the machine may be shared), averaged over the steps.
        Between runs the baseline solve is timed again (``t_solve_min``): both minima are
        taken over the same stretch of machine load."""
        best = np.full(n + 1, np.inf)
        for _ in range(repeat):
            last = [0.0]

            def stamp(frac, last=last):
                j, now = round(frac * n), time.perf_counter()
                if j >= 3:  # the closing report repeats step n: min keeps the real one
                    best[j] = min(best[j], now - last[0])
                last[0] = time.perf_counter()

            fn(stamp)
            with single_thread_blas():
                t_solve_min[0] = min(t_solve_min[0], _best(lambda: lu_m.solve(b), 10))
        return float(best[3:].mean())

    def run(progress):
        return dyn.run_moving(P, V_th, 54.5, R_th, F, 1.6, h, n, initial="standby", progress=progress)

    from fem.transient import run_transient

    t_mov = per_step(run, 12)
    t_fix = per_step(lambda pr: run_transient(P, V_th, 54.5, R_th, h, n, initial="standby", progress=pr), 12)
    dyn.BandSolver = Refactor
    try:
        t_movr = per_step(run, 2)
    finally:
        dyn.BandSolver = BandSolver
    t_solve = t_solve_min[0]  # the least disturbed baseline, over the whole run
    ms = lambda x: f"{x * 1e3:.3f} ms"  # noqa: E731
    print(
        f"mesh refine {a.refine}: {nf + 1} unknowns, {bu.size} band unknowns; "
        f"Schur vs sparse solution agree to {err:.1e}"
    )
    print(f"  one solve, existing LU: COLAMD {ms(t_colamd)}, MMD(A'+A) {ms(t_mmd)}; baseline {ms(t_solve)}")
    print(f"  one solve at a new gap, Schur  {ms(t_schur)}   = {t_schur / t_solve:.2f} x solve")
    print(f"  one solve at a new gap, refactor {ms(t_ref)} = {t_ref / t_solve:.2f} x solve")
    print(f"  fixed-armature step            {ms(t_fix)}   = {t_fix / t_solve:.2f} x solve")
    print(f"  moving step, Schur             {ms(t_mov)}   = {t_mov / t_solve:.2f} x solve")
    print(f"  moving step, refactor          {ms(t_movr)}   = {t_movr / t_solve:.2f} x solve")
    print(
        f"  refactor / Schur: per solve {t_ref / t_schur:.1f}, per step {t_movr / t_mov:.1f}; "
        f"moving / fixed step {t_mov / t_fix:.2f}"
    )
    if a.profile:
        parts = profile(run, n, 12)
        print("  moving step by part (inside the loop, per step; the wrappers add ~1 us per call):")
        for label, t in parts.items():
            print(f"    {label:45s} {ms(t)} = {t / t_solve:.2f} x solve")


if __name__ == "__main__":
    main()
