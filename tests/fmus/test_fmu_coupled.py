"""The four FMUs coupled through the Thevenin drive interface (fmus/README.md): the
UL 1034 impact with detection, activation and restoration, the supply books, and the
first-order error of the mode-change times in the communication step."""

import numpy as np
import pytest
from fmu_master import cosimulate

PARAMS = {
    "coil": {"n_e": 2, "R_e[1]": 2e7, "R_e[2]": 5e7, "G_e[1]": 3e3, "G_e[2]": 1e4},
    "circuit": {"activation": 1, "V_up": 95.0, "t_switch": 4e-4, "i_safe": 0.22},
    "detector": {"method": 2, "T_s": 1e-4, "threshold": 0.12, "n_learn": 20, "learn_sigma": False},
    "load": {"kind": 3, "t_start": 0.005},
}
REC = [
    "coil.x",
    "coil.i",
    "coil.q",
    "coil.V_sens",
    "circuit.mode",
    "circuit.E_supply",
    "circuit.t_act",
    "circuit.t_restore",
    "detector.t_alarm",
    "load.F_ex",
]


@pytest.fixture(scope="module")
def ul1034(fmu_paths):
    return cosimulate(fmu_paths, PARAMS, 0.05, 1e-4, REC)


def test_detect_activate_restore(ul1034):
    t, r = ul1034
    t_alarm, t_act, t_rest = r["detector.t_alarm"][-1], r["circuit.t_act"][-1], r["circuit.t_restore"][-1]
    assert 0.005 < t_alarm < 0.01
    # t_switch = 4 T_s >= 2 H: activation exactly at t_alarm + t_switch (both on the grid)
    assert t_act == pytest.approx(t_alarm + 4e-4, abs=1e-12)
    assert t_act < t_rest < 0.05
    mode = r["circuit.mode"]
    assert set(np.unique(mode)) == {0, 1, 2} and np.all(np.diff(mode) >= 0)
    k = np.searchsorted(t, t_rest - 1e-12)
    assert r["coil.i"][k - 1] >= 0.22  # seen at the point before the switch
    assert r["coil.i"][-1] == pytest.approx(12.2 / 54.5, rel=1e-2)  # back to the nominal current


def test_supply_energy_books(ul1034):
    # E_supply = V_sup q(t_act) + V_up (q(t_rest) - q(t_act)) + V_sup (q(end) - q(t_rest))
    t, r = ul1034
    q = r["coil.q"]
    ka = np.searchsorted(t, r["circuit.t_act"][-1] - 1e-12)
    kr = np.searchsorted(t, r["circuit.t_restore"][-1] - 1e-12)
    E = 12.2 * q[ka] + 95.0 * (q[kr] - q[ka]) + 12.2 * (q[-1] - q[kr])
    assert r["circuit.E_supply"][-1] == pytest.approx(E, rel=1e-12)


def test_restoration_time_error_is_first_order(fmu_paths):
    # mode changes take effect at communication points: the activation a step or two
    # after the alarm sample, the restoration one or two steps after i crosses i_safe.
    # The error of t_restore against a fine step is O(H): a few H at most, slope of
    # log error vs log H near 1 (measured 1.2; the delays are whole steps, so the
    # errors scatter between 1 and 3 H).
    Hs = np.array([1e-4, 5e-5, 2.5e-5, 1.25e-5])
    fine = cosimulate(fmu_paths, PARAMS, 0.02, 3.125e-6, ["circuit.t_restore"])[1]["circuit.t_restore"][-1]
    err = np.array(
        [
            abs(
                cosimulate(fmu_paths, PARAMS, 0.02, H, ["circuit.t_restore"])[1]["circuit.t_restore"][-1]
                - fine
            )
            for H in Hs
        ]
    )
    assert np.all(err <= 3 * Hs), err / Hs
    slope = np.polyfit(np.log(Hs), np.log(err), 1)[0]
    assert 0.7 < slope < 1.5, (err, slope)
