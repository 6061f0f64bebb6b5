"""The circuit FMU driven alone: modes, timing, Thevenin drive and supply energy."""

import numpy as np
import pytest
from fmu_master import Slave, run

OUT = ["V_th", "R_th", "L_th", "S_th", "i_join", "mode", "t_act", "t_restore", "v_C", "P_supply", "E_supply"]


def drive(t_alarm=0.005, i_of_t=lambda t: 0.02 + 10.0 * max(0.0, t - 0.008)):
    """Synthetic coil: current ramp after activation; q = integral of i (exact)."""

    def q(t):
        return 0.02 * t + 5.0 * max(0.0, t - 0.008) ** 2

    return dict(
        i=i_of_t,
        q=q,
        alarm=lambda t: t >= t_alarm - 1e-12,
        t_alarm=lambda t: t_alarm if t >= t_alarm - 1e-12 else -1.0,
    )


@pytest.mark.parametrize(
    "mech, V_th, R_th, L_th, S_th",
    [(1, 95.0, 1.0, 0.0, 0.0), (2, 95.0 - 3.0, 1.0, 0.0, 1 / 1e-4), (3, 12.0, 1.0 + 2.0, 0.5, 0.0)],
)
def test_modes_timing_and_drive(fmu_paths, mech, V_th, R_th, L_th, S_th):
    params = dict(
        activation=mech,
        V_sup=12.0,
        Z_x=500.0,
        V_up=95.0,
        C=1e-4,
        V_C0=3.0,
        L_s=0.5,
        i_2=0.4,
        i_safe=0.05,
        t_switch=0.002,
        R_on=1.0,
        R_s=2.0,
    )
    t, r = run(fmu_paths["circuit"], 0.02, 1e-4, OUT, params=params, inputs=drive())
    # alarm at 5 ms, t_switch 2 ms: activation exactly at 7 ms (on the grid)
    assert r["t_act"][-1] == pytest.approx(0.007, abs=1e-12)
    act = (t >= 0.007 - 1e-12) & (r["mode"] == 1)
    sb = t < 0.007 - 1e-12
    assert np.all(r["mode"][sb] == 0) and np.all(r["V_th"][sb] == 12.0) and np.all(r["R_th"][sb] == 500.0)
    assert np.all(r["V_th"][act] == V_th) and np.all(r["R_th"][act] == R_th)
    assert np.all(r["L_th"][act] == L_th) and np.all(r["S_th"][act] == S_th)
    # restoration at the first communication point after the one where i >= i_safe:
    # i = 0.02 + 10 (t - 0.008) reaches 0.05 at 11 ms -> mode 2 at 11.1 ms (delay h)
    assert r["t_restore"][-1] == pytest.approx(0.0111, abs=1e-12)
    rest = r["mode"] == 2
    assert np.all(r["V_th"][rest] == 12.0) and np.all(r["R_th"][rest] == 1.0)
    assert np.all(r["L_th"][rest] == 0.0)
    if mech == 3:
        assert np.all(r["i_join"] == 0.4)


def test_supply_energy_is_exact_for_the_charge_input(fmu_paths):
    # E_supply = sum over modes of V_mode (q_end - q_start): exact for the given q(t)
    params = dict(activation=1, V_sup=12.0, V_up=95.0, i_safe=0.05, t_switch=0.002)
    t, r = run(fmu_paths["circuit"], 0.02, 1e-4, OUT, params=params, inputs=drive())
    q = np.array([drive()["q"](tk) for tk in t])
    i = np.array([drive()["i"](tk) for tk in t])
    V = np.where(r["mode"] == 1, 95.0, 12.0)
    assert np.allclose(r["P_supply"], V * i, rtol=1e-14, atol=0)
    t1, t2 = 0.007, 0.0111
    qa, qb, qe = (drive()["q"](x) for x in (t1, t2, 0.02))
    E = 12.0 * qa + 95.0 * (qb - qa) + 12.0 * (qe - qb)
    assert r["E_supply"][-1] == pytest.approx(E, rel=1e-12)
    assert np.all(np.diff(r["E_supply"]) >= 0)
    assert q[0] == 0.0


def test_capacitor_voltage_follows_the_charge(fmu_paths):
    params = dict(activation=2, V_up=95.0, C=1e-4, V_C0=3.0, i_safe=1.0, t_switch=0.0)
    t, r = run(fmu_paths["circuit"], 0.02, 1e-4, OUT, params=params, inputs=drive(t_alarm=0.004))
    # alarm seen at 4 ms with t_switch = 0: activation at the next point, 4.1 ms
    ta = r["t_act"][-1]
    assert ta == pytest.approx(0.0041, abs=1e-12)
    k = np.searchsorted(t, ta + 1e-12)
    qa = drive()["q"](ta)
    q = np.array([drive()["q"](x) for x in t[k:]])
    assert np.allclose(r["v_C"][k:], 3.0 + (q - qa) / 1e-4, rtol=1e-12)


def test_no_activation(fmu_paths):
    t, r = run(fmu_paths["circuit"], 0.01, 1e-4, OUT, params=dict(activation=0), inputs=drive(t_alarm=0.001))
    assert np.all(r["mode"] == 0) and r["t_act"][-1] == -1.0


def test_alarm_without_t_alarm_uses_the_time_seen(fmu_paths):
    s = Slave(fmu_paths["circuit"], params=dict(t_switch=0.001))
    for k in range(30):
        if k == 10:
            s.set(alarm=True)
        s.step(1e-4)
    # seen at the 1.0 ms point; activation at 1.0 + 1.0 ms
    assert s.get("t_act")[0] == pytest.approx(0.002, abs=1e-12)
    s.free()
