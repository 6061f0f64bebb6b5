"""Controllers: the geometry of Appendix C and chapter 3, gradients, Riccati solutions."""

import numpy as np
import pytest
from scipy.linalg import solve_continuous_are

from arm import PlanarArm, simulate
from arm.controllers import (
    ICMAR,
    IDMAR,
    ActiveJacobianTranspose,
    JointPD,
    ModifiedJacobianTranspose,
    RecruitingJacobianTranspose,
    _kleinman,
    auxiliary_target,
    line_offset,
)
from arm.errors import ArmParameterError, ReachError

ARM4 = PlanarArm([0.3, 0.31, 0.1, 0.1], [1.75, 1.25, 0.3, 0.05], [0.01, 0.01, 0.0002, 0.00002])
ARM3P = PlanarArm([0.3, 0.31, 0.2], [1.75, 1.25, 0.3], [0.01, 0.01, 0.0002], passive=[0], friction=[1.0])


def appendix_c(P, P0, Pd):
    """Appendix C as printed in (C.1), (C.3), (C.5), (C.6)."""
    m = (Pd[1] - P0[1]) / (Pd[0] - P0[0])
    x = -m / (1 + m**2) * (P0[1] - P[1] - m * P0[0] - P[0] / m)
    y = m * (x - P0[0]) + P0[1]
    return np.array([x - P[0], y - P[1]])


def test_line_offset_matches_appendix_c_formula():
    rng = np.random.default_rng(1)
    for _ in range(20):
        P, P0, Pd = rng.uniform(-1, 1, (3, 2))
        # (C.6) is the vector from P to the foot P_dn; ours points from the line to P
        assert np.allclose(line_offset(P, P0, Pd), -appendix_c(P, P0, Pd), atol=1e-12)
    # the vector form also handles a vertical line, where the slope m is infinite
    assert np.allclose(line_offset([0.3, 0.5], [0, 0], [0, 1]), [0.3, 0.0], atol=1e-15)
    with pytest.raises(ArmParameterError, match="coincide"):
        line_offset([0, 0], [1, 1], [1, 1])


def test_modified_jt_torque_is_the_gradient_of_the_two_springs():
    x0 = ARM4.forward_kinematics(np.radians([80, 40, 50, 70]))
    c = ModifiedJacobianTranspose(ARM4, [0.0, 0.1], 100.0, 0.9, [1, 1, 1, 1], x0)

    def V(q):
        x = ARM4.forward_kinematics(q)
        return 0.5 * c.k * (c.w1 * np.sum((x - c.x_d) ** 2) + c.w2 * np.sum(line_offset(x, x0, c.x_d) ** 2))

    q = np.radians([70, 50, 40, 60])
    h = 1e-6
    grad = np.array([(V(q + h * e) - V(q - h * e)) / (2 * h) for e in np.eye(4)])
    # with qd = 0 the torque is -dV/dq; central difference error ~1e-10
    assert np.allclose(c.torque(0, q, np.zeros(4), None), -grad, atol=1e-8)


def test_auxiliary_frame_relations_3_5_and_3_6():
    rng = np.random.default_rng(2)
    x_d = np.array([0.0, 0.46])
    for _ in range(10):
        q = rng.uniform(-2, 2, 3)
        xs, xds = auxiliary_target(ARM3P, q, x_d, 1)
        c, s = np.cos(q[0]), np.sin(q[0])
        R = np.array([[c, s], [-s, c]])
        # (3.5): Delta x* = R_{-q1} Delta x
        assert np.allclose(xs - xds, R @ (ARM3P.forward_kinematics(q) - x_d), atol=1e-14)


def test_active_controller_leaves_the_passive_joint_alone_and_converges():
    q0 = np.radians([30, 40, 50])
    ctrl = ActiveJacobianTranspose(ARM3P, [0.0, 0.46], [7, 6], [0.9, 0.8])
    assert ctrl.torque(0, q0, np.zeros(3), None)[0] == 0.0
    tr = simulate(ARM3P, ctrl, q0, 3.0, 5e-3, rtol=1e-7, atol=1e-9)
    assert np.all(tr.u[:, 0] == 0.0)
    # (3.15): H_1l qd^l = -mu (q1 - q1(0)) along the reach (tolerance: integrator ~1e-6)
    res = [ARM3P.mass_matrix(q)[0] @ qd + 1.0 * (q[0] - q0[0]) for q, qd in zip(tr.q, tr.qd)]
    assert np.max(np.abs(res)) < 1e-5
    with pytest.raises(ArmParameterError, match="first joints passive"):
        ActiveJacobianTranspose(ARM4, [0, 0.1], 1.0, [1, 1, 1])


def test_kleinman_iterations_reach_the_schur_solution():
    c = ICMAR(ARM4, np.radians([100, 60, 70, 80]), [8, 7, 6, 5], [1, 0.9, 0.8, 0.7], [7, 6, 5, 4], 5, 5)
    q0 = np.radians([80, 40, 50, 70])
    A, B = c.model(q0, np.zeros(4))
    Q, R = c.weights(0.0, q0)
    P = solve_continuous_are(A, B, Q, R)
    G = np.linalg.solve(R, B.T @ P)
    # start from a perturbed stabilising gain: converges to the same gain
    Gk = _kleinman(A, B, Q, R, 1.3 * G)
    assert Gk is not None
    assert np.max(np.abs(Gk - G)) < 1e-7 * np.max(np.abs(G))
    # the closed loop of the augmented model is stable
    assert np.max(np.linalg.eigvals(A - B @ G).real) < 0


def test_icmar_starts_with_zero_torque_and_reaches_the_goal():
    q0, qd_ = np.radians([80, 40, 50, 70]), np.radians([100, 60, 70, 80])
    c = ICMAR(ARM4, qd_, [8, 7, 6, 5], [1, 0.9, 0.8, 0.7], [7, 6, 5, 4], 5, 5, update_period=0.02)
    tr = simulate(ARM4, c, q0, 2.0, 2e-3, rtol=1e-6, atol=1e-8)
    assert np.allclose(tr.u[0], 0.0)  # u is a state starting at rest: no torque step
    assert np.degrees(np.abs(tr.q[-1] - qd_)).max() < 0.05
    # PD with the same gains jumps to K (q_d - q0) at t = 0
    pd = JointPD(qd_, [8, 7, 6, 5], [1, 0.9, 0.8, 0.7])
    assert np.allclose(pd.torque(0, q0, np.zeros(4), None), np.diag(pd.K) * (qd_ - q0))


def test_idmar_approaches_icmar_as_the_sample_time_shrinks():
    q0, qd_ = np.radians([80, 40, 50, 70]), np.radians([100, 60, 70, 80])
    args = (ARM4, qd_, [8, 7, 6, 5], [1, 0.9, 0.8, 0.7], [7, 6, 5, 4], 5, 5)
    ref = simulate(ARM4, ICMAR(*args, update_period=0.01), q0, 1.5, 2e-3, rtol=1e-6, atol=1e-8)
    errs = []
    for Ts in (0.04, 0.01):
        tr = simulate(ARM4, IDMAR(*args, update_period=Ts), q0, 1.5, 2e-3, rtol=1e-6, atol=1e-8)
        errs.append(np.abs(tr.speed - ref.speed).max())
    assert errs[1] < errs[0]
    assert errs[1] < 0.1 * ref.speed.max()


def test_recruiting_share_ramps_with_distance():
    a = PlanarArm(ARM3P.lengths, ARM3P.masses, ARM3P.inertias)
    q0 = np.radians([30, 40, 50])
    x0 = a.forward_kinematics(q0)
    c = RecruitingJacobianTranspose(a, [0.0, 0.46], [7, 6], [1.0, 0.9, 0.8], x0, 0.5, 0.1)
    assert c.share(q0) == 0.0
    u = c.torque(0, q0, np.array([0.2, 0, 0]), None)
    assert u[0] == pytest.approx(-0.2)  # only the joint friction while not recruited
    with pytest.raises(ArmParameterError, match="d_full < d_on"):
        RecruitingJacobianTranspose(a, [0.0, 0.46], [7, 6], [1, 0.9, 0.8], x0, 0.1, 0.5)


def test_unreachable_target_is_a_clear_error():
    with pytest.raises(ReachError, match="reaches from 0 m to 0.81 m"):
        ModifiedJacobianTranspose(ARM4, [1.0, 0.5], 10.0, 0.5, [1, 1, 1, 1], [0, 0.5])
