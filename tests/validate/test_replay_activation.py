"""The replay with a capacitor or inductor activation (cosim.lumped.replay_activation)
against closed forms of the analytic coil at a fixed opening (a linear inductance)."""

import math

import numpy as np
import pytest
from scipy.linalg import expm

from cosim.lumped.coil import CoilParams
from cosim.lumped.constants import MU0
from cosim.lumped.eddy_cells import NO_EDDY
from cosim.lumped.replay_activation import replay_activation

COIL = CoilParams(870, 1.6e-3, 6.11e-5, 1.26e-5, 54.5, 1.58, NO_EDDY)
X = 1e-4
L = MU0 * 870**2 * 1.6e-3 / (6.11e-5 + 1.26e-5 + X)  # H, the analytic coil at X
T_ACT = 0.004
BASE = dict(V_sup=12.0, Z_x=500.0, V_up=95.0, R_on=2.0, C=5e-4, V_C0=10.0, L_s=0.1, i_2=0.5, R_s=3.0)
I_SB = 12.0 / 554.5


def _replay(**kw):
    t = np.linspace(0.0, 0.02, 201)
    res = replay_activation(COIL, t, np.full(t.size, X), {**BASE, **kw}, T_ACT)
    return t, res


def test_capacitor_is_the_series_rlc():
    # L di/dt + R i + v_C = V_up, C dv_C/dt = i from (i_sb, V_C0): the state's matrix
    # exponential. rtol 1e-9 of the integrator: 1e-6 of the current's range is far above
    # its error and far below any modelling slip (the R_on or V_C0 terms are 1e-2).
    t, res = _replay(activation="capacitor")
    R = 54.5 + 2.0
    A = np.array([[-R / L, -1.0 / L], [1.0 / 5e-4, 0.0]])
    b = np.array([95.0 / L, 0.0])
    xp = np.linalg.solve(A, -b)  # the steady state (i = 0, v_C = V_up)
    want_i, want_v = [], []
    for tt in t:
        if tt <= T_ACT + 1e-12:
            want_i.append(I_SB)
            want_v.append(10.0)
        else:
            y = xp + expm(A * (tt - T_ACT)) @ (np.array([I_SB, 10.0]) - xp)
            want_i.append(y[0])
            want_v.append(y[1])
    span = np.ptp(want_i)
    assert np.abs(res["i"] - want_i).max() < 1e-6 * span
    assert np.abs(res["v_C"] - want_v).max() < 1e-6 * 95.0
    after = t > T_ACT + 1e-12
    V_sens = 95.0 - np.asarray(want_v) - 2.0 * np.asarray(want_i)
    assert res["V_sens"][after] == pytest.approx(V_sens[after], abs=1e-5)


@pytest.mark.parametrize("rule", ["flux", "energy"])
def test_inductor_is_the_junction_then_the_rl_decay(rule):
    # the junction of two inductances (thesis 5.68 for the energy rule), then
    # (L + L_s) di/dt = V_sup - (R_c + R_on + R_s) i
    t, res = _replay(activation="inductor", junction=rule)
    Ls, i2 = 0.1, 0.5
    if rule == "flux":
        i_a = (L * I_SB + Ls * i2) / (L + Ls)
    else:
        i_a = math.sqrt((L * I_SB**2 + Ls * i2**2) / (L + Ls))
    R = 54.5 + 2.0 + 3.0
    i_inf = 12.0 / R
    want = np.where(t <= T_ACT + 1e-12, I_SB, i_inf + (i_a - i_inf) * np.exp(-(t - T_ACT) * R / (L + Ls)))
    assert np.abs(res["i"] - want).max() < 1e-6 * np.ptp(want)
    # the coil's terminal voltage L di/dt + R_c i after the junction
    after = t > T_ACT + 1e-12
    di = -(i_a - i_inf) * R / (L + Ls) * np.exp(-(t - T_ACT) * R / (L + Ls))
    assert res["V_sens"][after] == pytest.approx((L * di + 54.5 * want)[after], rel=1e-5)
