"""The suppression element (freewheel diode / clamp) inside the coil FMU, driven through
raw FMI calls (FMPy's FMU2Slave, as another tool would) against the analytic R-L law."""

import numpy as np
import pytest
from fmu_master import Slave, run

MU0 = 4e-7 * np.pi
P = dict(N=870.0, A_eq=0.0016, l=6.11e-5, R_c=54.5, m=1.6)
OUT = ["i", "V_sens", "i_s", "q_s", "q", "E_suppression", "E_ohm", "W_mag", "W_mech", "clamp"]
# stand-by 12 V / 500 ohm; at T0 the drive opens to 0 V behind 2 kohm (V_term would jump
# to -2000 i0 = -43 V): the 30 V clamp takes the coil current until it falls to
# V_s / R_th = 15 mA, then the coil decays through R_th + R_c
V_S, R_TH, T0, H = 30.0, 2000.0, 2e-3, 1e-4


def _drive(t):
    return dict(V_th=12.0, R_th=500.0) if t < T0 - 1e-12 else dict(V_th=0.0, R_th=R_TH)


def _clamped_run(path, slave=None):
    return run(
        path,
        0.03,
        H,
        OUT,
        params=dict(P),
        inputs=dict(V_th=lambda t: _drive(t)["V_th"], R_th=lambda t: _drive(t)["R_th"], V_s=V_S, F_ex=0.0),
        slave=slave,
    )


def _analytic(t):
    """i(t), the release time and the element's energy: L di/dt = -V_s - R_c i while it
    conducts (i > V_s / R_th), L di/dt = -(R_th + R_c) i after."""
    R_c = P["R_c"]
    L = MU0 * P["N"] ** 2 * P["A_eq"] / P["l"]
    i0 = 12.0 / (500.0 + R_c)
    tau, a, i_off = L / R_c, i0 + V_S / R_c, V_S / R_TH
    t_off = T0 + tau * np.log(a / (i_off + V_S / R_c))
    s = t - T0
    decay = i_off * np.exp(-(t - t_off) * (R_TH + R_c) / L)
    i = np.where(t < T0, i0, np.where(t < t_off, a * np.exp(-s / tau) - V_S / R_c, decay))
    T = t_off - T0  # V_s int (i - i_s) dt over the conduction, i_s = V_s / R_th
    E = V_S * (a * tau * (1 - np.exp(-T / tau)) - (V_S / R_c) * T - i_off * T)
    return i, t_off, E, L


def test_clamp_pins_v_sens_and_releases_at_zero_element_current(fmu_paths):
    t, r = _clamped_run(fmu_paths["coil"])
    i_ex, t_off, E_ex, L = _analytic(t)
    # the internal solver runs at rtol 1e-9 and locates the release as a state event:
    # 1e-7 of i0 leaves two orders of margin
    assert np.max(np.abs(r["i"] - i_ex)) < 1e-7 * i_ex[0]
    on = r["clamp"] > 0.5
    assert np.array_equal(on, (t >= T0 - 1e-12) & (t < t_off))  # from T0 to the release (5.3 ms)
    assert np.allclose(r["V_sens"][on], -V_S, rtol=0, atol=1e-9)  # pinned at -V_s
    after = t > t_off
    assert after.sum() > 50 and np.all(r["V_sens"][after] > -V_S)  # released above it
    assert np.allclose(r["V_sens"][after], -R_TH * r["i"][after], rtol=1e-9, atol=0)
    # the drive delivers V_s / R_th while the element conducts; it carries the rest, i - i_s > 0
    assert np.allclose(r["i_s"][on], V_S / R_TH, rtol=1e-12, atol=0)
    assert np.all(r["i"][on] - r["i_s"][on] > 0)
    assert r["E_suppression"][-1] == pytest.approx(E_ex, rel=1e-7)
    assert np.all(r["E_suppression"][t < T0] == 0.0)
    # the books of the FMU alone: supply V_th q_s = ohmic + magnetic + element, with
    # W_mag = L i^2 / 2 (no motion: W_mech = 0)
    supply = 12.0 * r["q_s"][int(round(T0 / H))]  # 12 V over [0, T0), 0 V after
    books = r["E_ohm"][-1] + r["W_mag"][-1] - r["W_mag"][0] + r["E_suppression"][-1]
    assert r["W_mag"][0] == pytest.approx(0.5 * L * i_ex[0] ** 2, rel=1e-9)
    assert books == pytest.approx(supply, rel=1e-8)
    assert np.all(r["W_mech"] == 0.0)
    # q_s differs from the coil's charge q by the element's charge
    assert r["q"][-1] - r["q_s"][-1] > 0


def test_no_element_without_v_s(fmu_paths):
    # V_s = 0 (the input's start): the same drive gives V_sens = -R_th i, far below -30 V
    _, r = run(
        fmu_paths["coil"],
        0.005,
        H,
        OUT,
        params=dict(P),
        inputs=dict(V_th=lambda t: _drive(t)["V_th"], R_th=lambda t: _drive(t)["R_th"]),
    )
    assert r["V_sens"].min() < -40.0 and not r["clamp"].any() and np.all(r["E_suppression"] == 0.0)


def test_clamp_switches_off_when_the_drive_rises(fmu_paths):
    # the element conducts; the drive then returns to 12 V / 500 ohm at a communication
    # point: V_th - R_th i > -V_s at once, so the element opens there (no crossing inside
    # a step for the solver to find) and V_sens = V_th - R_th i again
    s = Slave(fmu_paths["coil"], params=dict(P), inputs=dict(V_th=12.0, R_th=500.0, V_s=V_S))
    s.set(V_th=0.0, R_th=R_TH)
    s.step(1e-3)
    (on, V) = s.get("clamp", "V_sens")
    assert on and V == pytest.approx(-V_S, abs=1e-12)
    s.set(V_th=12.0, R_th=500.0)
    on, V, i = s.get("clamp", "V_sens", "i")
    assert not on and V == pytest.approx(12.0 - 500.0 * i, rel=1e-12)
    s.free()


def test_fmi3_build_clamps_the_same(fmu_paths, fmu3_paths):
    # the FMI 3.0 layer over the same model: the same run through fmpy's FMU3Slave
    from fmu_master3 import Slave3

    _, r2 = _clamped_run(fmu_paths["coil"])
    _, r3 = _clamped_run(fmu3_paths["coil"], slave=Slave3)
    for k in OUT:
        assert np.array_equal(r2[k], r3[k]), k
