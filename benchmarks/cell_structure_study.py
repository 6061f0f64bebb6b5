"""Eddy-cell structures beyond the shipped one, fitted on the solid training runs and held
out on the 95 V recoveries (the fit's equation error, not a replay).

The training runs are the shipped solid calibration's own (its ``[provenance]``: the held
switch-on and the five ``--motion`` cases at the 1.25e-5 s step, written every 5e-5 s),
rerun here with the field kept at every row, so that the armature's own flux linkage
``psi_a`` (at the window's mid-line, :func:`fem.statics.armature_flux_linkage`) is known
in the transient.

**The bypass.** Statically ``psi = psi_a + psi_l(x, i)`` (the table's leakage). In a
transient the FEM's ``psi - psi_a - psi_l(x, i)`` is not 0: it follows the eddy MMF
``theta = N (i - i_a(psi_a, x))`` (``i_a`` the table's armature current) as
``P_b(x) theta``, flux the eddy currents push out of the armature. The study fits
``P_b(x) = a + b C / (C + x)`` (``C = l + x0``) to those fields and prints it.

Each structure adds design columns to the shipped one's, ``(psi_a - lowpass_k(psi_a)) /
N^2`` (non-negative reluctances, the time constants searched as in
:func:`cosim.lumped.fit.fit_cells_runs`, with the x_eddy rows at the shipped weight):

- ``cells``: the shipped structure (it reproduces the shipped fit's per-run errors);
- ``motional``: a signed motional current, ``v psi_a`` and its 0.2 ms low-pass;
- ``gap gain``: each cell's reluctance scaled by ``1 + b_k g0 / (g0 + x)``
  (``g0 = 10 um``, ``b_k`` signed), a stiffness that moves with the gap;
- ``gap gain 2``: the same with ``g0 = 10`` and ``200 um``; ``... + motional``: both;
- ``bypass``: the cells driven by ``psi_a`` solved from ``psi_a + P_b(x) theta = psi -
  psi_l(x, i)`` (the law above) instead of ``psi - psi_l``; ``bypass + gap gain``: both.

Printed per structure: the fit's objective, each training motion case's x_eddy error (the
largest over its peak, in-sample) and the held-out ones: the three recoveries on the
stored 0.2 ms rows and on the FEM rerun at a step-converged 1.25e-5 s written every
5e-5 s ("fine"), and ``contact_3000`` (stored rows), each in the window of ``selfsense
validate`` (replay). On the shipped structure this equation error matches the replay
metric within 0.1 points; for the others it is what a replay would see only if the
engines held the added terms (they do not). Numbers: docs/validation.md, "Cell structures
held out" (about 1-2 min on the loaded 2-core machine).

    PYTHONPATH=. python benchmarks/cell_structure_study.py [--cells 6]
"""

import argparse
import math
import time
import tomllib
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares, lsq_linear

from cosim.calibrate_case import armature_laws, x_eddy_factors
from cosim.fem_case import load_case, simulate
from cosim.lumped.fit import lowpass
from cosim.results import read_results
from cosim.validate import window
from cosim.validate_profiles import PROFILES, fem_curves, load_profile_case, stored_path
from fem.statics import armature_flux_linkage

__all__ = ["STRUCTURES", "training_runs", "held_out_runs", "bypass_law", "fit_structure", "x_eddy_error"]

ROOT = Path(__file__).resolve().parents[1]
CAL = ROOT / "data" / "calibration" / "fem_solid.toml"
TABLE = ROOT / "data" / "fem" / "tables_linear.csv"
RECOVERIES = ("recovery_8ms", "recovery_12ms", "recovery_16ms")
N = 870.0
C_GAP = 6.11e-5 + 12.6e-6  # m, l + x0 of the cases
TAU_MOTION = 2e-4  # s, the motional current's low-pass
# structure: (gap-gain scales g0 in m, with the motional columns, with the bypass)
STRUCTURES = {
    "cells": ((), False, False),
    "motional": ((), True, False),
    "gap gain": ((1e-5,), False, False),
    "gap gain 2": ((1e-5, 2e-4), False, False),
    "gap gain 2 + motional": ((1e-5, 2e-4), True, False),
    "bypass": ((), False, True),
    "bypass + gap gain": ((1e-5,), False, True),
}


class _Laws:
    """The table's laws (:func:`cosim.calibrate_case.armature_laws`), read once."""

    def __init__(self):
        self.psi, self.arm = armature_laws(TABLE)

    def leakage(self, x, i) -> np.ndarray:
        """The static leakage linkage ``psi - psi_a`` (Wb) at each ``(x, i)``."""
        return np.array(
            [self.psi.psi(float(a), float(c)) - self.arm.psi(float(a), float(c)) for a, c in zip(x, i)]
        )

    def i_arm(self, psi_a, x) -> np.ndarray:
        """The armature branch's static current (A) at each ``(psi_a, x)``."""
        return np.array([self.arm.current(float(a), float(p)) for p, a in zip(psi_a, x)])


LAWS = _Laws()


def _raw(t, i, psi, x, coil: dict, t0: float, w=None, psi_a=None) -> dict:
    """A run's FEM arrays, its x_eddy factors (1/A, zero outside the mask ``w``) and, when
    the field was kept, the armature's own linkage ``psi_a`` (Wb)."""
    t, i, psi, x = (np.asarray(a, float) for a in (t, i, psi, x))
    xf = x_eddy_factors(t, i, psi, x, coil, t0)
    return {
        "t": t,
        "i": i,
        "psi": psi,
        "x": x,
        "xf": xf if w is None else np.where(w, xf, 0.0),
        "psi_a": psi_a,
    }


def training_runs() -> list:
    """The shipped solid calibration's training runs, rerun from its provenance with the
    field at every row: the held switch-on (no x_eddy rows) and each ``--motion`` case."""
    prov = tomllib.loads(CAL.read_text())["provenance"]
    cases = [(prov["case"], prov["training_overrides"])] + [
        (p, prov["motion_overrides"]) for p in prov["motion_case"]
    ]
    runs = []
    for path, over in cases:
        case = load_case(ROOT / path, [*over, "solver.snapshot_interval=5e-5"])
        fr = simulate(case)
        snaps = sorted(fr.res.snapshots.values(), key=lambda s: s[0])
        ts = np.array([s[0] for s in snaps])
        psi_a = np.interp(fr.time, ts, [armature_flux_linkage(fr.P, s[1]) for s in snaps])
        x = fr.table["x"] if case["solver"]["motion"] else np.full(fr.time.size, case["geometry"]["x"])
        t0 = float(case["solver"]["hold_until"]) or float(case["load"]["t_start"])
        runs.append(_raw(fr.time, fr.table["i"], fr.table["psi"], x, case["coil"], t0, psi_a=psi_a))
    runs[0]["xf"] = None
    return runs


def _held_out(name: str, fem: dict) -> dict:
    case = load_profile_case(PROFILES[name], "solid")
    t0 = float(case["solver"]["hold_until"]) or float(case["load"]["t_start"])
    w, _ = window(
        fem["time"], fem, t0, float(case["geometry"]["x"]), False, float(case["solver"]["t_activate"])
    )
    return _raw(fem["time"], fem["i"], fem["psi"], fem["x"], case["coil"], t0, w)


def held_out_runs() -> dict:
    """The recoveries on their stored rows and rerun at a step-converged 1.25e-5 s written
    every 5e-5 s ("fine"), and ``contact_3000``: ``{label: run}``."""
    out = {}
    for name in RECOVERIES:
        prof = PROFILES[name]
        out[f"{name} stored"] = _held_out(name, read_results(stored_path(prof, "solid")))
        fine = fem_curves(prof, "solid", extra=("solver.step=1.25e-5", "run.output_interval=5e-5"))
        out[f"{name} fine"] = _held_out(name, fine)
    c3000 = read_results(stored_path(PROFILES["contact_3000"], "solid"))
    out["contact_3000 stored"] = _held_out("contact_3000", c3000)
    return out


def bypass_law(runs) -> tuple:
    """``(a, b, rms)``: ``P_b(x) = a + b C / (C + x)`` (Wb/A) fitted to the runs' excess
    leakage ``psi - psi_a - psi_l(x, i)`` against their eddy MMF (samples with
    ``|theta| > 1 A``), and the fit's RMS residual over the RMS excess."""
    A, y = [], []
    for r in runs:
        theta = N * (r["i"] - LAWS.i_arm(r["psi_a"], r["x"]))
        eps = r["psi"] - r["psi_a"] - LAWS.leakage(r["x"], r["i"])
        m = np.abs(theta) > 1.0
        A.append(np.column_stack([theta[m], theta[m] * C_GAP / (C_GAP + r["x"][m])]))
        y.append(eps[m])
    M, rhs = np.vstack(A), np.concatenate(y)
    ab = np.linalg.lstsq(M, rhs, rcond=None)[0]
    return float(ab[0]), float(ab[1]), float(np.sqrt(np.mean((M @ ab - rhs) ** 2) / np.mean(rhs**2)))


def _fit_run(raw: dict, law) -> dict:
    """The fit's arrays of a run: the cells' drive ``pa``, the target ``b = i - i_a(pa,
    x)`` (A), ``v`` (m/s), the current weight ``wi`` (1/A); with a bypass ``law`` ``(a,
    b)`` the drive solves ``pa + P_b(x) N (i - i_a(pa, x)) = psi - psi_l`` (fixed point)."""
    t, i, x = raw["t"], raw["i"], raw["x"]
    free = raw["psi"] - LAWS.leakage(x, i)
    pa = free.copy()
    if law is not None:
        P_b = law[0] + law[1] * C_GAP / (C_GAP + x)
        for _ in range(50):
            new = free - P_b * N * (i - LAWS.i_arm(pa, x))
            done = np.max(np.abs(new - pa)) < 1e-12
            pa = new
            if done:
                break
    b = i - LAWS.i_arm(pa, x)
    return {"t": t, "b": b, "pa": pa, "x": x, "v": np.gradient(x, t), "wi": 1.0 / np.ptp(i), "xf": raw["xf"]}


def _columns(run: dict, taus, structure) -> np.ndarray:
    """The design of one run (A per A/Wb): the cells, their gap gains, the motional current."""
    gains, motional = structure[:2]
    t, pa = run["t"], run["pa"]
    cells = [(pa - lowpass(t, pa, tau)) / N**2 for tau in taus]
    cols = list(cells)
    for g0 in gains:
        cols += [c * (g0 / (g0 + run["x"])) for c in cells]
    if motional:
        u = run["v"] * pa / N**2
        cols += [u, lowpass(t, u, TAU_MOTION)]
    return np.column_stack(cols)


def _rows(runs, taus, structure, weight: float):
    """The weighted least-squares rows of all runs and their right-hand side."""
    A, y = [], []
    for r in runs:
        D = _columns(r, taus, structure)
        A.append(r["wi"] * D)
        y.append(r["wi"] * r["b"])
        if r["xf"] is not None:
            A.append(math.sqrt(weight) * r["xf"][:, None] * D)
            y.append(math.sqrt(weight) * r["xf"] * r["b"])
    return np.vstack(A), np.concatenate(y)


def _solve(runs, taus, structure, weight: float) -> np.ndarray:
    """Coefficients: the cells' reluctances non-negative, the added terms signed."""
    A, y = _rows(runs, taus, structure, weight)
    s = np.linalg.norm(A, axis=0)
    s[s == 0] = 1.0
    n = len(taus)
    lb = np.r_[np.zeros(n), np.full(A.shape[1] - n, -np.inf)]
    return lsq_linear(A / s, y, bounds=(lb, np.inf), method="bvls").x / s


def fit_structure(runs, structure, cells: int = 6, weight: float = 0.3):
    """Fit a structure to the runs (:func:`_fit_run` arrays): ``(taus (s), coefficients,
    objective)``."""
    lo, hi = math.log(1e-6), math.log(1.0)

    def residual(u):
        taus = np.exp(u)
        c = _solve(runs, taus, structure, weight)
        A, y = _rows(runs, taus, structure, weight)
        return A @ c - y

    best = None
    for shift in (-0.5, 0.0, 0.5):
        u0 = np.clip(np.linspace(lo + 3.0, hi - 2.0, cells) + shift, lo, hi)
        r = least_squares(residual, u0, bounds=(lo, hi), max_nfev=200)
        if best is None or r.cost < best.cost:
            best = r
    assert best is not None  # three starts ran
    taus = np.exp(best.x)
    return taus, _solve(runs, taus, structure, weight), float(2.0 * best.cost)


def x_eddy_error(run: dict, taus, coef, structure) -> float:
    """The run's largest x_eddy error over its peak (in its window)."""
    return float(np.max(np.abs((_columns(run, taus, structure) @ coef - run["b"]) * run["xf"])))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=6, help="cells of every structure (shipped: 6)")
    args = ap.parse_args()
    t0 = time.perf_counter()
    train, held = training_runs(), held_out_runs()
    a, b, rms = bypass_law(train)
    print(f"FEM runs: {time.perf_counter() - t0:.0f} s")
    print(
        f"bypass: P_b(x) = {1e6 * a:.1f} + {1e6 * b:.1f} C/(C + x) uWb/A, "
        f"RMS residual {100 * rms:.1f} % of the excess"
    )
    print("x_eddy error / peak, % (training motion cases in-sample; held out)")
    print("structure | objective | training motion cases | " + " | ".join(held))
    # each run's drive and target, without and with the bypass, formed once
    runs = {
        bypass: ([_fit_run(r, law) for r in train], [_fit_run(r, law) for r in held.values()])
        for bypass, law in ((False, None), (True, (a, b)))
    }
    for name, structure in STRUCTURES.items():
        tr, ho_runs = runs[structure[2]]
        taus, coef, cost = fit_structure(tr, structure, args.cells)
        ins = " / ".join(f"{100 * x_eddy_error(r, taus, coef, structure):.1f}" for r in tr[1:])
        ho = " | ".join(f"{100 * x_eddy_error(r, taus, coef, structure):.2f}" for r in ho_runs)
        print(f"{name} | {cost:.4f} | {ins} | {ho}", flush=True)


if __name__ == "__main__":
    main()
