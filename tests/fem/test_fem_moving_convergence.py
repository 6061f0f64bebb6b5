"""Time-step and mesh convergence of x(t) and V_sens(t) of the solid-armature
separation (the Figs 5.9-5.13 case on the coarse mesh of the fast figures, 25 ms).

Time: BDF2 + trapezoidal mechanics with the force corrector is second order; errors
against a run at h/4 of the finest step, max over t = 5..25 ms every 1 ms (steps chosen
so that the load switch at 5 ms is a step boundary).
Mesh: levels 0-2 of ``mesh.refine`` (every size halved per level); the observed order
from successive differences (level 3, 44640 DOFs, costs 90 s, too much for CI).
"""

import numpy as np
import pytest

from cosim.fem_case import load_case, simulate
from cosim.gallery import fem as _fem

T_Q = np.arange(0.005, 0.02500001, 0.001)


def run(*extra):
    case = load_case(
        _fem.CASE,
        ("materials.armature=solid",)
        + _fem.FAST[:4]
        + ("run.stop_time=0.025", "run.output_interval=0.001")
        + extra,
    )
    fr = simulate(case)
    t, c = fr.res.time, fr.res.columns
    return np.interp(T_Q, t, c["x"]), np.interp(T_Q, t, c["V_sens"])


@pytest.mark.slow
def test_time_step_convergence_second_order():
    hs = np.array([5e-4, 2.5e-4, 1.25e-4, 6.25e-5])
    xr, Vr = run(f"solver.step={hs[-1] / 4}")
    ex, eV = [], []
    for h in hs:
        x, V = run(f"solver.step={h}")
        ex.append(np.max(abs(x - xr)) / np.max(abs(xr)))
        eV.append(np.max(abs(V - Vr)))
    sx = np.polyfit(np.log(hs), np.log(ex), 1)[0]
    sV = np.polyfit(np.log(hs), np.log(eV), 1)[0]
    print(f"time-step slopes: x {sx:.2f}, V_sens {sV:.2f}; errors x {ex}, V {eV}")
    # theory 2; the window allows the reference's own error at the finest step
    assert 1.7 < sx < 2.4 and 1.7 < sV < 2.4
    assert ex[0] < 1e-3 and eV[0] < 1e-2  # 0.5 ms is already accurate to 0.1 % / 10 mV


@pytest.mark.slow
def test_mesh_convergence():
    sols = [run("solver.step=2.5e-4", f"mesh.refine={lev}") for lev in (0, 1, 2)]
    dx = [np.max(abs(sols[k + 1][0] - sols[k][0])) / np.max(abs(sols[-1][0])) for k in (0, 1)]
    dV = [np.max(abs(sols[k + 1][1] - sols[k][1])) for k in (0, 1)]
    order_V = np.log2(dV[0] / dV[1])
    print(f"mesh: x changes {dx} (relative), V_sens changes {dV} V, observed order {order_V:.2f}")
    # V_sens: measured 0.040 V, 0.021 V (order 0.93; level 3 adds 0.013 V): first order
    # at best, as the inductance on this graded mesh with re-entrant pole corners
    assert 0.5 < order_V < 1.6
    assert dV[1] < 0.05 * abs(sols[-1][1]).max()
    # x: mesh-converged to 0.2 % of the travel already at level 0 (the force converges
    # fast); the changes do not shrink visibly at this size, so bound them instead
    assert max(dx) < 5e-3
