"""Metrics against analytic profiles, and the stability checks of chapter 2."""

import doctest

import numpy as np
import pytest

import arm.actuators
import arm.controllers
import arm.dynamics
import arm.metrics
from arm import PlanarArm, simulate
from arm.controllers import JacobianTranspose
from arm.errors import ArmParameterError
from arm.metrics import (
    accel_decel_ratio,
    bell_end,
    damping_bound,
    log_dimensionless_jerk,
    lyapunov_w,
    minimum_jerk_reference,
    movement_window,
    peak_to_mean_speed,
    reach_metrics,
    settling_time,
    speed_peaks,
    stability_conditions,
    straightness,
)

L, T = 0.3, 0.8


def minimum_jerk(n=4001):
    t = np.linspace(0, T, n)
    tau = t / T
    s = L * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)
    v = L / T * (30 * tau**2 - 60 * tau**3 + 30 * tau**4)
    e = np.array([0.6, 0.8])
    return t, np.outer(s, e), np.outer(v, e)


def test_minimum_jerk_values():
    t, x, v = minimum_jerk()
    speed = np.hypot(*v.T)
    # 1.875 = v_peak / (L/T); trapezoid error on 4001 points ~1e-7
    assert peak_to_mean_speed(t, speed) == pytest.approx(1.875, abs=1e-6)
    assert accel_decel_ratio(t, speed) == pytest.approx(1.0, abs=1e-3)
    assert speed_peaks(speed) == 1
    assert straightness(x) == pytest.approx(0.0, abs=1e-12)
    # T^3/v_pk^2 * int jerk^2 = 720 / 1.875^2 = 204.8 for minimum jerk
    # second-order differences on 4001 points: error ~4e-6
    assert log_dimensionless_jerk(t, v) == pytest.approx(-np.log(204.8), abs=2e-5)
    # with the exact acceleration only one difference is taken
    tau = t / T
    acc = np.outer(L / T**2 * (60 * tau - 180 * tau**2 + 120 * tau**3), [0.6, 0.8])
    assert log_dimensionless_jerk(t, v, acc) == pytest.approx(-np.log(204.8), abs=2e-5)


def padded_minimum_jerk(dt, t0=0.3137, t_end=2.0):
    """A minimum-jerk reach of L over T starting at t0, at rest before and after, on a
    grid of step dt (t0 not on the grid)."""
    t = np.arange(int(round(t_end / dt)) + 1) * dt
    tau = np.clip((t - t0) / T, 0, 1)
    s = L * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)
    v = L / T * (30 * tau**2 - 60 * tau**3 + 30 * tau**4)
    a = L / T**2 * (60 * tau - 180 * tau**2 + 120 * tau**3)
    e = np.array([0.6, 0.8])
    return t, np.outer(s, e), np.outer(v, e), np.outer(a, e)


@pytest.mark.parametrize("dt", [1e-3, 2e-3])
def test_minimum_jerk_reach_reads_symmetric(dt):
    # the speed window is symmetric in time, so a symmetric bell reads 1 and 0.5 whatever
    # the sampling; the crossings are interpolated and the peak refined by a parabola,
    # so the remaining error is O(dt^2) of the crossing times (< 1e-4 here)
    t, x, v, a = padded_minimum_jerk(dt)
    m = reach_metrics(t, x, v, x[-1], a=a)
    assert m["accel_decel_ratio"] == pytest.approx(1.0, abs=0.01)
    assert m["peak_fraction"] == pytest.approx(0.5, abs=0.01)
    assert m["accel_decel_ratio"] == pytest.approx(1.0, abs=1e-3)
    assert m["n_peaks"] == 1 and m["straightness"] < 1e-12
    assert m["bell_peak_fraction"] == m["peak_fraction"]
    ref = minimum_jerk_reference()
    lo, hi = ref["window"]
    assert m["movement_start"] == pytest.approx(0.3137 + lo * T, abs=dt**2 * 100)
    assert m["movement_end"] == pytest.approx(0.3137 + hi * T, abs=dt**2 * 100)
    assert m["t_peak"] == pytest.approx(0.3137 + T / 2, abs=dt**2 * 10)
    # the reference under the same window, computed analytically, against the sampled
    # measurement: trapezoid on dt-samples ~ (dt/T)^2 relative
    assert m["peak_to_mean"] == pytest.approx(ref["peak_to_mean"], rel=1e-4)
    # the jerk uses the whole samples inside the window (up to dt shorter at each end)
    assert m["log_dimensionless_jerk"] == pytest.approx(ref["log_dimensionless_jerk"], abs=0.05)


def test_distance_band_window_was_biased():
    # why the window changed: cut at the 2 % distance band, the same reach reads 1.37
    t, x, v, _ = padded_minimum_jerk(1e-3, t0=0.0)
    s = np.hypot(*v.T)
    k = int(np.searchsorted(t, settling_time(t, x, x[-1]))) + 1
    assert accel_decel_ratio(t[:k], s[:k]) == pytest.approx(1.37, abs=0.01)


def test_minimum_jerk_reference_limits():
    # a vanishing threshold recovers the whole-movement values 1.875 and -ln 204.8
    ref = minimum_jerk_reference(1e-9, n=400_001)
    assert ref["peak_to_mean"] == pytest.approx(1.875, rel=1e-4)
    assert ref["log_dimensionless_jerk"] == pytest.approx(-np.log(204.8), abs=1e-3)
    assert minimum_jerk_reference(0.02)["peak_to_mean"] == pytest.approx(1.739, abs=1e-3)


def test_a_rebound_after_the_main_movement_counts():
    # a main bell and a 10 % rebound well after it: two peaks over the whole record,
    # and the movement ends after the rebound
    t = np.linspace(0, 3, 3001)
    s = np.exp(-(((t - 0.5) / 0.1) ** 2)) + 0.1 * np.exp(-(((t - 1.8) / 0.1) ** 2))
    t_on, t_off = movement_window(t, s)
    assert speed_peaks(s) == 2
    assert t_off == pytest.approx(1.8 + 0.1 * np.sqrt(np.log(5)), abs=1e-3)  # 0.1 e^-u^2 = 0.02
    assert t_on == pytest.approx(0.5 - 0.1 * np.sqrt(np.log(50)), abs=1e-3)
    # the main bell ends at its own 2 % crossing, symmetric to its rise
    assert bell_end(t, s) == pytest.approx(0.5 + 0.1 * np.sqrt(np.log(50)), abs=1e-3)
    x = np.column_stack([np.cumsum(s) * (t[1] - t[0]), np.zeros_like(t)])
    m = reach_metrics(t, x, np.column_stack([s, np.zeros_like(t)]), x[-1])
    assert m["bell_peak_fraction"] == pytest.approx(0.5, abs=1e-3)
    assert m["peak_fraction"] == pytest.approx((0.5 - t_on) / (t_off - t_on), abs=1e-3)


@pytest.mark.parametrize("threshold", [0.0, 1.0, -0.1])
def test_movement_window_rejects_bad_threshold(threshold):
    with pytest.raises(ArmParameterError, match="threshold"):
        movement_window([0, 1, 2], [0, 1, 0], threshold)


def test_movement_window_needs_motion():
    with pytest.raises(ArmParameterError, match="never moves"):
        movement_window([0, 1, 2], [0, 0, 0])


def test_dimensionless_jerk_converges_at_second_order():
    errs, hs = [], []
    for n in (101, 201, 401, 801):
        t, _, v = minimum_jerk(n)
        errs.append(abs(log_dimensionless_jerk(t, v) + np.log(204.8)))
        hs.append(t[1] - t[0])
    slope = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert 1.8 < slope < 2.2  # second-order differences (edge_order=2): rate 2


def test_two_peaks_and_settling():
    t = np.linspace(0, 2, 2001)
    speed = np.exp(-(((t - 0.4) / 0.1) ** 2)) + 0.5 * np.exp(-(((t - 1.2) / 0.1) ** 2))
    assert speed_peaks(speed) == 2
    assert speed_peaks(speed, prominence=0.6) == 1
    x = np.column_stack([1 - np.exp(-3 * t), np.zeros_like(t)])
    # |x - 1| = e^{-3t} <= 0.02 from t = ln(50)/3 = 1.304 s
    assert settling_time(t, x, [1.0, 0.0]) == pytest.approx(np.log(50) / 3, abs=2e-3)
    assert settling_time(t, x, [1.0, 0.0], tol=1e-6) == np.inf


def test_straightness_of_a_half_circle():
    th = np.linspace(np.pi, 0, 501)
    x = np.column_stack([np.cos(th), np.sin(th)])
    assert straightness(x) == pytest.approx(0.5, abs=1e-12)  # radius over diameter


@pytest.mark.parametrize("module", [arm.dynamics, arm.metrics, arm.controllers, arm.actuators])
def test_docstring_examples(module):
    failures, _ = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert failures == 0


ARM4 = dict(
    lengths=[0.3, 0.31, 0.1, 0.1], masses=[1.75, 1.25, 0.3, 0.05], inertias=[0.01, 0.01, 0.0002, 0.00002]
)


def jt_reach(C, t_end=1.0):
    a = PlanarArm(**ARM4)
    q0 = np.radians([80, 40, 50, 70])
    x_d = np.array([0.0, 0.1])
    traj = simulate(a, JacobianTranspose(a, x_d, 10.0, C), q0, t_end, 2e-3, rtol=1e-9, atol=1e-11)
    return a, traj, x_d


def test_condition_2_9_depends_on_damping_as_the_theorem_says():
    # b of (2.9) tends to 2 as the damping grows (K J C^-1 H C^-1 J^T -> 0) and turns
    # negative for weak damping: Table 2.2's set one violates it, set two satisfies it.
    results = {}
    for name, C in (
        ("one", [1.2, 0.5, 0.1, 0.1]),
        ("two", [1.0, 0.9, 0.8, 0.7]),
        ("stiff", [20.0, 20.0, 20.0, 20.0]),
    ):
        a, traj, x_d = jt_reach(C)
        results[name] = stability_conditions(a, traj, 10.0, C, x_d, gamma=0.5)
    assert results["one"]["b"] < 0 < results["two"]["b"] < results["stiff"]["b"] < 2
    assert results["stiff"]["b"] > 1.99
    assert 0 <= results["two"]["holds_2_8"] <= 1


def test_condition_2_8_vanishes_at_rest_on_target():
    a = PlanarArm(**ARM4)
    from arm.simulate import Trajectory

    q = np.radians([[80, 40, 50, 70]])
    x = a.forward_kinematics(q[0])[None]
    tr = Trajectory(np.zeros(1), q, np.zeros((1, 4)), np.zeros((1, 4)), x, np.zeros((1, 2)), np.zeros((1, 0)))
    st = stability_conditions(a, tr, 10.0, [1, 1, 1, 1], x[0], gamma=0.5)
    assert st["lhs"][0] == pytest.approx(0.0, abs=1e-15)


def directional_w_rate(a, ctrl, traj, C, x_d, k=10.0, eps=1e-6):
    """dW/dt along the closed loop's vector field by a central difference of W (A.4) at
    (q +- eps qd, qd +- eps qdd): independent of h, error O(eps^2) ~ 1e-12 relative."""
    out = []
    for q, qd in zip(traj.q, traj.qd):
        qdd = a.acceleration(q, qd, ctrl.torque(0.0, q, qd, None))
        out.append(
            (
                lyapunov_w(a, q + eps * qd, qd + eps * qdd, k, C, x_d)
                - lyapunov_w(a, q - eps * qd, qd - eps * qdd, k, C, x_d)
            )
            / (2 * eps)
        )
    return np.array(out)


@pytest.mark.parametrize("C, printed_miss", [([1.2, 0.5, 0.1, 0.1], 1e-2), ([1.0, 0.9, 0.8, 0.7], 3e-4)])
def test_dw_dt_matches_a5_with_the_corrected_sign(C, printed_miss):
    # (A.5) is an identity dW/dt = -qd^T C qd - K^2 dx^T J C^-1 J^T dx - K h once h has
    # (-1/2 Hdot + S); measured 1e-10 of max|dW/dt| (the difference quotient's error).
    # With the printed (-1/2 Hdot - S) it misses by 2.2 % (set one) and 0.07 % (set two)
    a = PlanarArm(**ARM4)
    q0, x_d = np.radians([80, 40, 50, 70]), np.array([0.0, 0.1])
    ctrl = JacobianTranspose(a, x_d, 10.0, C)
    traj = simulate(a, ctrl, q0, 1.0, 2e-3, rtol=1e-9, atol=1e-11)
    rate = directional_w_rate(a, ctrl, traj, C, x_d)
    scale = np.abs(rate).max()
    good = stability_conditions(a, traj, 10.0, C, x_d, gamma=0.5)
    bad = stability_conditions(a, traj, 10.0, C, x_d, gamma=0.5, form="printed")
    assert np.abs(good["w_rate"] - rate).max() < 1e-4 * scale
    assert np.abs(good["w_rate"] - rate).max() < 1e-8 * scale
    assert np.abs(bad["w_rate"] - rate).max() > printed_miss * scale
    # W of (A.4) decays along the reach (to 15 % of its start in 1 s with set one)
    assert good["w"][-1] < 0.5 * good["w"][0]


def test_stability_conditions_reject_an_unknown_form():
    a, traj, x_d = jt_reach([1.0, 0.9, 0.8, 0.7], t_end=0.1)
    with pytest.raises(ArmParameterError, match="form"):
        stability_conditions(a, traj, 10.0, [1.0, 0.9, 0.8, 0.7], x_d, 0.5, form="plus")


def test_integrated_closed_loop_2_13_and_damping_bound():
    C = [1.0, 0.9, 0.8, 0.7]
    a, traj, x_d = jt_reach(C, t_end=2.0)
    db = damping_bound(a, traj, 10.0, C, x_d)
    # trapezoid quadrature on 2 ms samples: error O(h^2) of momenta ~0.1 N m s -> < 1e-5
    assert db["identity_residual"] < 1e-5
    assert np.all(db["satisfied"]) == bool(np.all(traj.q[:, 1:] >= 0))
    # a wrong bias would break the identity: (2.13) is not satisfied by a JT run with
    # the stiffness misreported
    db_bad = damping_bound(a, traj, 11.0, C, x_d)
    assert db_bad["identity_residual"] > 100 * db["identity_residual"]


def test_reach_metrics_keys():
    a, traj, x_d = jt_reach([1.0, 0.9, 0.8, 0.7])
    m = reach_metrics(traj.t, traj.x, traj.v, x_d)
    assert set(m) >= {
        "straightness",
        "peak_to_mean",
        "accel_decel_ratio",
        "n_peaks",
        "settling_time",
        "log_dimensionless_jerk",
        "final_error",
        "t_peak",
        "peak_fraction",
        "movement_start",
        "movement_end",
        "movement_time",
    }
