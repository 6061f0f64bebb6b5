"""Torque saturation and controller sample time, both off by default."""

import numpy as np
import pytest

from arm import PlanarArm, simulate
from arm.actuators import NoisySensors, Sampled, Saturated
from arm.controllers import ICMAR, JacobianTranspose, JointPD
from arm.errors import ArmParameterError

ARM4 = dict(
    lengths=[0.3, 0.31, 0.1, 0.1], masses=[1.75, 1.25, 0.3, 0.05], inertias=[0.01, 0.01, 0.0002, 0.00002]
)
Q0, X_D, C = np.radians([80, 40, 50, 70]), np.array([0.0, 0.1]), [1.0, 0.9, 0.8, 0.7]


ARM2 = dict(lengths=[0.3, 0.3], masses=[1.5, 1.0], inertias=[0.02, 0.015])


def reach(wrap=lambda c: c, t_end=1.0, two_link=False):
    if two_link:
        a, q0, c = PlanarArm(**ARM2), np.radians([30.0, 60.0]), [1.0, 0.8]
    else:
        a, q0, c = PlanarArm(**ARM4), Q0, C
    return simulate(
        a,
        wrap(JacobianTranspose(a, X_D if not two_link else [0.1, 0.4], 10.0, c)),
        q0,
        t_end,
        2e-3,
        rtol=1e-9,
        atol=1e-11,
    )


def test_a_loose_limit_changes_nothing_a_tight_one_holds():
    free = reach()
    assert np.array_equal(reach(lambda c: Saturated(c, 1e3)).q, free.q)
    top = np.abs(free.u).max()
    tight = reach(lambda c: Saturated(c, 0.3 * top))
    assert np.abs(tight.u).max() <= 0.3 * top * (1 + 1e-12)
    assert np.abs(tight.q - free.q).max() > 1e-3  # the limit acts


def test_sample_time_converges_to_the_continuous_loop_at_first_order():
    # zero-order hold of a smooth law: the path error is O(T_s) (halves with T_s)
    free = reach(two_link=True)
    err = [np.abs(reach(lambda c, h=h: Sampled(c, h), two_link=True).x - free.x).max() for h in (8e-3, 4e-3)]
    assert err[1] < err[0] and 1.6 < err[0] / err[1] < 2.4
    held = reach(lambda c: Sampled(c, 8e-3), two_link=True)
    k = 4  # 8 ms = 4 output samples
    assert np.all(held.u[1:k] == held.u[0])  # held between samples
    assert not np.array_equal(held.u[k], held.u[0])


def test_the_thesis_arm_needs_a_fast_controller():
    # the fastest mode of the damped distal links of Table 2.3 decays at 7.1e3 /s
    # (eigenvalue of the ICMAR model at the start): a held damping torque is unstable
    # once T_s exceeds about 2 / 7.1e3 s ~ 0.3 ms, so at 125 Hz the reach diverges
    from arm.errors import DivergenceError

    with pytest.raises(DivergenceError):
        reach(lambda c: Sampled(c, 8e-3), t_end=0.2)


def test_sensor_noise_enters_the_law_with_its_stated_spread():
    # joint PD: u(noisy) - u(clean) = -K n_q - C n_qd, so over many samples its standard
    # deviation is sqrt(K^2 sq^2 + C^2 sqd^2) per joint (500 draws: ~3 % sampling error)
    K, Cd, sq, sqd = 8.0, 0.9, 1e-3, 2e-2
    pd = JointPD(np.radians([100, 60, 70, 80]), K, Cd)
    noisy = NoisySensors(pd, sq, sqd, 1e-3, seed=3)
    q, qd = Q0, np.full(4, 0.1)
    diff = np.array([noisy.torque(k * 1e-3, q, qd, None) - pd.torque(0.0, q, qd, None) for k in range(500)])
    assert diff.std(axis=0) == pytest.approx(np.full(4, np.hypot(K * sq, Cd * sqd)), rel=0.12)
    assert abs(diff.mean()) < 4 * np.hypot(K * sq, Cd * sqd) / np.sqrt(2000)
    # held within a period, reproducible from the seed, different for another seed
    assert np.array_equal(noisy.torque(0.0101, q, qd, None), noisy.torque(0.0109, q, qd, None))
    again = NoisySensors(pd, sq, sqd, 1e-3, seed=3)
    assert np.array_equal(again.torque(0.2, q, qd, None), noisy.torque(0.2, q, qd, None))
    other = NoisySensors(pd, sq, sqd, 1e-3, seed=4)
    assert not np.array_equal(other.torque(0.2, q, qd, None), noisy.torque(0.2, q, qd, None))


def test_zero_noise_is_the_noiseless_reach_and_noise_still_converges():
    free = reach(two_link=True)
    quiet = reach(lambda c: NoisySensors(c, 0.0, 0.0, 2e-3), two_link=True)
    # the same loop, integrated in 2 ms pieces (the sensor's samples): solver tolerance
    assert np.abs(quiet.x - free.x).max() < 1e-6
    # 1 mrad and 10 mrad/s of noise move the path by far less than the reach (0.2 m)
    noisy = reach(lambda c: NoisySensors(c, 1e-3, 1e-2, 2e-3, seed=1), two_link=True)
    dev = np.abs(noisy.x - free.x).max()
    assert 1e-5 < dev < 3e-3


def test_bad_actuator_options():
    a = PlanarArm(**ARM4)
    jt = JacobianTranspose(a, X_D, 10.0, C)
    with pytest.raises(ArmParameterError, match="u_max"):
        Saturated(jt, 0.0)
    with pytest.raises(ArmParameterError, match="sample time"):
        Sampled(jt, -1.0)
    ic = ICMAR(a, np.radians([100, 60, 70, 80]), [8, 7, 6, 5], C, [7, 6, 5, 4], 5.0, 5.0)
    with pytest.raises(ArmParameterError, match="idmar"):
        Sampled(ic, 0.01)
    with pytest.raises(ArmParameterError, match="update period"):
        NoisySensors(ic, 1e-3, 1e-3, 0.002)
    with pytest.raises(ArmParameterError, match="sigma"):
        NoisySensors(jt, -1.0, 0.0, 0.01)
