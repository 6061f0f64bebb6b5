"""The co-simulation error against the monolithic reference shrinks with the
communication step H at first order: the mode changes take effect at communication
points (Jacobi: activation 2 H late when the alarm sample is on the grid, restoration
between H and 2 H late; Gauss-Seidel: activation exact, restoration less than H late)."""

import numpy as np

from cosim.master import cosimulate
from cosim.reference import simulate
from cosim.scenario import load_scenario
from cosim.thesis_data import DATA

HS = np.array([4e-4, 2e-4, 1e-4, 5e-5, 2.5e-5])
BASE = ["run.output_interval=4e-4"]


def errors(fmu_dir, coupling):
    path = DATA / "scenarios" / "activation_direct.toml"
    ref = simulate(load_scenario(path, BASE))
    e_i, e_t = [], []
    for H in HS:
        co = cosimulate(
            load_scenario(path, BASE + [f"cosim.step={H}", f"cosim.coupling={coupling}"]), fmu_dir
        )
        e_i.append(np.sqrt(np.mean((co.columns["coil.i"] - ref.columns["i"]) ** 2)))
        e_t.append(co.summary["t_safe"] - ref.summary["t_safe"])
    return np.array(e_i), np.array(e_t)


def test_jacobi_is_first_order(fmu_dir):
    e_i, e_t = errors(fmu_dir, "jacobi")
    slope = np.polyfit(np.log(HS), np.log(e_i), 1)[0]
    assert 0.8 < slope < 1.2, (e_i, slope)  # measured 0.98
    # restoration: the 2 H activation delay shifts the whole ramp, plus H..2H at the end
    assert np.all(e_t >= HS - 1e-12)
    assert 0.8 < np.polyfit(np.log(HS), np.log(e_t), 1)[0] < 1.2, e_t  # measured 0.97


def test_gauss_seidel_is_at_least_first_order(fmu_dir):
    e_i, e_t = errors(fmu_dir, "gauss-seidel")
    # the restoration delay is a sawtooth in [0, H): the error is bounded by a first-order
    # term and falls at least as fast (measured slope 2.1 over this range, by the sawtooth)
    # with the detector's samples (T_s = 1 ms) on the grid activation is exact and the
    # restoration less than H late; at H = 0.4 ms the alarm sample falls inside a step
    on_grid = np.abs(1e-3 / HS - np.round(1e-3 / HS)) < 1e-9
    assert np.all(e_t >= -1e-12) and np.all(e_t <= np.where(on_grid, 1, 2) * HS + 1e-12), e_t
    assert np.polyfit(np.log(HS), np.log(e_i), 1)[0] > 0.8
    ej, _ = errors(fmu_dir, "jacobi")
    assert np.all(e_i <= ej)
