"""Mesh convergence of the inductance L and the force F (default geometry, three
refinements), and the small-gap comparison with the magnetic-circuit model.

Run: ``PYTHONPATH=. python benchmarks/fem_convergence.py``; the tables go into docs/fem.md.
"""

from __future__ import annotations

from fem.build import build_problem
from fem.geometry import EcoreGeometry
from fem.materials import MU0
from fem.mesh import MeshSpec
from fem.statics import solve_static

N, I_SB, L_TAB = 870, 12.0 / 554.5, 6.11e-5


def convergence():
    print("| opening x | level | DOFs | L (H) | f_m eggshell (N) | f_m virtual work (N) |")
    print("|---|---|---|---|---|---|")
    for x in (0.0, 2e-4, 1e-3):
        for lev in range(4):
            spec = MeshSpec().refined(lev)
            g = EcoreGeometry(x=x + 1e-6)
            r = solve_static(build_problem(g, N, spec=spec), I_SB)
            dg = 5e-7
            wp = solve_static(build_problem(g.with_(x=g.x + dg), N, spec=spec), I_SB).W_co
            wm = solve_static(build_problem(g.with_(x=g.x - dg), N, spec=spec), I_SB).W_co
            P = build_problem(g, N, spec=spec)
            print(
                f"| {x * 1e3:g} mm | {lev} | {P.ndof} | {r.L:.5g} | {r.f_egg:.5g} | "
                f"{-(wp - wm) / (2 * dg):.5g} |"
            )


def small_gaps():
    print(
        "\n| opening x (um) | gap x0 + x (um) | L FEM (H) | L lumped, l = 6.11e-5 (H) | "
        "l_eff FEM (m) | f_m FEM at 21.6 mA (N) | f_m lumped (N) |"
    )
    print("|---|---|---|---|---|---|---|")
    for x in (0.0, 5e-6, 1e-5, 2e-5, 5e-5, 1e-4, 2e-4, 5e-4, 1e-3, 2e-3):
        g = EcoreGeometry(x=x)
        r = solve_static(build_problem(g, N), I_SB)
        Ll = MU0 * N**2 * 0.0016 / (L_TAB + g.gap)
        fl = 0.5 * Ll / (L_TAB + g.gap) * I_SB**2
        print(
            f"| {x * 1e6:g} | {g.gap * 1e6:.1f} | {r.L:.4g} | {Ll:.4g} | "
            f"{MU0 * N**2 * 0.0016 / r.L - g.gap:.3e} | {r.f_egg:.4g} | {fl:.4g} |"
        )


if __name__ == "__main__":
    convergence()
    small_gaps()
