"""Step convergence of the held-out FEM profiles of ``selfsense validate``.

Every profile and armature is run at the step ``h`` and at ``h / 2`` (default ``h`` =
:data:`cosim.validate_profiles.STEP`) and the change of i, x, V_sens and x_eddy is printed
as its largest value and its RMS over the output rows, in % of the ``h / 2`` curve's range.
The held-out profiles are step-converged when halving changes i, x and V_sens by less than
0.2 % of their ranges (docs/validation.md, "Step-converged profiles").

    python benchmarks/validate_step_convergence.py [--step H] [PROFILE ...]
"""

import argparse
import time

import numpy as np

from cosim.validate_profiles import PROFILES, STEP, fem_curves

__all__ = ["step_change"]

QUANTITIES = ("i", "x", "V_sens", "x_eddy")


def step_change(profile: str, variant: str, h: float) -> dict:
    """``{q: (max, rms)}``: the change of each quantity from step ``h`` to ``h / 2`` (s),
    in % of the range of the ``h / 2`` curve; ``"wall"``: the two runs' wall time (s)."""
    p, t0 = PROFILES[profile], time.perf_counter()
    a = fem_curves(p, variant, [f"solver.step={h:g}"])
    b = fem_curves(p, variant, [f"solver.step={h / 2:g}"])
    assert np.allclose(a["time"], b["time"])  # the same output rows
    out: dict = {"wall": time.perf_counter() - t0}
    for q in QUANTITIES:
        d, rng = np.abs(a[q] - b[q]), float(np.ptp(b[q])) or 1.0
        out[q] = (100 * d.max() / rng, 100 * float(np.sqrt(np.mean(d**2))) / rng)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--step", type=float, default=STEP, help="the step h, s")
    ap.add_argument("profiles", nargs="*", default=[n for n in PROFILES if n != "separation"])
    a = ap.parse_args()
    print(f"halving h = {a.step:g} s: max (RMS) change in % of the range")
    print("| profile | variant | " + " | ".join(QUANTITIES) + " | wall (s) |")
    print("|---|---|" + "---|" * (len(QUANTITIES) + 1))
    for n in a.profiles:
        for v in PROFILES[n].variants:
            c = step_change(n, v, a.step)
            cells = " | ".join(f"{c[q][0]:.3f} ({c[q][1]:.3f})" for q in QUANTITIES)
            print(f"| {n} | {v} | {cells} | {c['wall']:.1f} |", flush=True)


if __name__ == "__main__":
    main()
