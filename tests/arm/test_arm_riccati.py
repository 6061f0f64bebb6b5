"""The time-varying Riccati option of ICMAR/IDMAR against closed forms and the
algebraic solution, and the explicit keys for the thesis's unstated choices."""

import numpy as np
import pytest
from scipy.linalg import expm, solve_continuous_are

from arm import PlanarArm
from arm.controllers import ICMAR, IDMAR, ActiveJacobianTranspose, riccati_backward
from arm.errors import ArmParameterError
from cosim.arm_case import DATA, build, load_case

ARM4 = dict(
    lengths=[0.3, 0.31, 0.1, 0.1], masses=[1.75, 1.25, 0.3, 0.05], inertias=[0.01, 0.01, 0.0002, 0.00002]
)
Q0, QD = np.radians([80, 40, 50, 70]), np.radians([100, 60, 70, 80])


def icmar(alpha, riccati, horizon=1.0, cls=ICMAR):
    return cls(
        PlanarArm(**ARM4),
        QD,
        [8, 7, 6, 5],
        [1, 0.9, 0.8, 0.7],
        [7, 6, 5, 4],
        alpha,
        5.0,
        0.01,
        riccati=riccati,
        horizon=horizon,
    )


@pytest.mark.parametrize("alpha, T", [(0.0, 0.5), (2.0, 1.0), (5.0, 0.6)])
def test_scalar_riccati_with_exponential_weights_has_a_closed_form(alpha, T):
    # dz/dt = v, Q = e^{alpha t}, R = e^{-alpha t}, P(T) = 0: with ds = e^{alpha t} dt the
    # equation is -dP/ds = 1 - P^2, so P(0) = tanh((e^{alpha T} - 1)/alpha)
    P = riccati_backward(
        [[0.0]], [[1.0]], lambda t: np.exp(alpha * t) * np.eye(1), lambda t: np.exp(-alpha * t) * np.eye(1), T
    )
    s = T if alpha == 0 else np.expm1(alpha * T) / alpha
    assert P[0, 0] == pytest.approx(np.tanh(s), rel=1e-8)


def test_long_horizon_converges_to_the_algebraic_solution():
    # time-invariant plant and weights (the ICMAR model at the start, alpha = 0) from
    # P(T) = 0: the error decays like exp(-2 |slowest closed-loop eigenvalue| T), with
    # that eigenvalue -0.96/s (measured: 7e-4 at T = 4 s, 1.4e-6 at 8 s, 7e-13 at 16 s)
    c = icmar(0.0, "frozen")
    A, B = c.model(Q0, np.zeros(4))
    Q, R = c.weights(0.0, Q0)
    P_are = solve_continuous_are(A, B, Q, R)
    P = riccati_backward(A, B, lambda t: Q, lambda t: R, 16.0)
    assert np.abs(P - P_are).max() < 1e-10 * np.abs(P_are).max()
    # a short horizon has not converged: the test can fail
    P_short = riccati_backward(A, B, lambda t: Q, lambda t: R, 0.2)
    assert np.abs(P_short - P_are).max() > 1e-2 * np.abs(P_are).max()


@pytest.mark.parametrize("cls", [ICMAR, IDMAR])
def test_time_varying_equals_frozen_without_a_schedule(cls):
    # alpha = 0: the weights do not change over the horizon, so the backward equation
    # starts and stays at the algebraic solution
    qd = np.radians([5.0, -3.0, 2.0, 1.0])
    frozen, tv = icmar(0.0, "frozen", cls=cls), icmar(0.0, "time-varying", cls=cls)
    if cls is ICMAR:
        frozen.update(0.3, Q0, qd, np.zeros(4))
        tv.update(0.3, Q0, qd, np.zeros(4))
        assert np.abs(tv.G - frozen.G).max() < 1e-6 * np.abs(frozen.G).max()
    else:
        frozen.u_hold[:] = tv.u_hold[:] = [0.1, -0.2, 0.05, 0.0]
        frozen.update(0.3, Q0, qd, None)
        tv.update(0.3, Q0, qd, None)
        assert np.abs(tv.u_hold - frozen.u_hold).max() < 1e-8


def discrete_riccati(A, B, Q_of, R_of, T, P_end, h):
    """P(0) of the Riccati difference equation of the zero-order-hold discretisation
    with step h and cost weights Q h, R h (input v held over each step): first-order
    accurate in h."""
    nz, m = B.shape
    E = np.zeros((nz + m, nz + m))
    E[:nz, :nz], E[:nz, nz:] = A, B
    Phi = expm(E * h)
    Ad, Bd = Phi[:nz, :nz], Phi[:nz, nz:]
    P = P_end
    for k in range(int(round(T / h)) - 1, -1, -1):
        BtPA = Bd.T @ P @ Ad
        P = Q_of(k * h) * h + Ad.T @ P @ Ad - BtPA.T @ np.linalg.solve(R_of(k * h) * h + Bd.T @ P @ Bd, BtPA)
    return P


def test_time_varying_riccati_matches_the_discrete_recursion():
    # the ICMAR problem at alpha = 5 (Q/R rising e^{10} over the 1 s horizon) solved by a
    # second method: the discrete recursion converges to the continuous P(0) at first
    # order in h (error halves with h)
    c = icmar(5.0, "time-varying")
    A, B = c.model(Q0, np.zeros(4))
    Q_of, R_of = c.scaled_weights(0.2, Q0)
    P_end = solve_continuous_are(A, B, Q_of(1.0), R_of(1.0))
    P = riccati_backward(A, B, Q_of, R_of, 1.0, P_end)
    err = [
        np.abs(discrete_riccati(A, B, Q_of, R_of, 1.0, P_end, h) - P).max() / np.abs(P).max()
        for h in (2e-3, 1e-3)
    ]
    assert err[1] < 2e-3  # measured 1.0e-3 at h = 1 ms
    assert 1.6 < err[0] / err[1] < 2.4
    # and the anticipation matters: the gain differs from the frozen one
    fr = icmar(5.0, "frozen")
    fr.update(0.2, Q0, np.zeros(4), np.zeros(4))
    c.update(0.2, Q0, np.zeros(4), np.zeros(4))
    assert np.linalg.norm(c.G - fr.G) > 0.05 * np.linalg.norm(fr.G)


def test_riccati_tolerance_of_the_controller_is_converged():
    c = icmar(5.0, "time-varying")
    A, B = c.model(Q0, np.zeros(4))
    Q_of, R_of = c.scaled_weights(0.5, Q0)
    P_end = solve_continuous_are(A, B, Q_of(1.0), R_of(1.0))
    G = [
        np.linalg.solve(
            R_of(0.0), B.T @ riccati_backward(A, B, Q_of, R_of, 1.0, P_end, rtol=r, atol=r * 1e-2)
        )
        for r in (1e-8, 1e-11)
    ]
    assert np.abs(G[0] - G[1]).max() < 1e-7 * np.abs(G[1]).max()  # measured 2e-10


def test_bad_riccati_options_are_rejected():
    with pytest.raises(ArmParameterError, match="riccati"):
        icmar(5.0, "sometimes")
    with pytest.raises(ArmParameterError, match="horizon"):
        icmar(5.0, "time-varying", horizon=0.0)
    with pytest.raises(ArmParameterError, match="horizon"):
        riccati_backward([[0.0]], [[1.0]], lambda t: np.eye(1), lambda t: np.eye(1), -1.0)


def test_case_keys_default_to_the_published_choices():
    # the unstated choices as explicit keys; their defaults keep the documented results
    arm, ctrl, *_ = build(load_case(DATA / "arm" / "ch4_icmar.toml"))
    assert ctrl.riccati == "frozen" and ctrl.attention == "signed" and ctrl.horizon == 1.0
    assert np.allclose(arm.com, arm.lengths / 2)  # mid-link centre of mass
    _, act, *_ = build(load_case(DATA / "arm" / "ch3_active.toml"))
    assert act.stiffness_frame == "auxiliary"
    _, tv, *_ = build(
        load_case(
            DATA / "arm" / "ch4_icmar.toml", ["controller.riccati=time-varying", "controller.horizon=0.5"]
        )
    )
    assert tv.riccati == "time-varying" and tv.horizon == 0.5


def test_base_frame_stiffness_rotates_k_and_equals_auxiliary_for_a_scalar():
    arm = PlanarArm([0.3, 0.3, 0.3], [1.0, 1.0, 0.5], [0.01, 0.01, 0.005], passive=[0], friction=[1.0])
    q, qd = np.radians([30, 40, 50]), np.zeros(3)
    x_d = [0.0, 0.46]
    ua = ActiveJacobianTranspose(arm, x_d, [7, 6], [0.9, 0.8]).torque(0, q, qd, None)
    ub = ActiveJacobianTranspose(arm, x_d, [7, 6], [0.9, 0.8], "base").torque(0, q, qd, None)
    assert np.abs(ua - ub).max() > 1e-3  # K = diag(7, 6): differs
    # base frame: the torque is J*^T of the base-frame force -K (x - x_d) rotated into
    # the auxiliary frame; with the Jacobian transpose of the actuated columns of the
    # full arm, J_a^T (-K dx), the same thing computed in the base frame
    full = PlanarArm([0.3, 0.3, 0.3], [1.0, 1.0, 0.5], [0.01, 0.01, 0.005])
    f = -np.diag([7.0, 6.0]) @ (full.forward_kinematics(q) - np.array(x_d))
    assert ub[1:] == pytest.approx(full.jacobian(q)[:, 1:].T @ f, abs=1e-12)
    us = [
        ActiveJacobianTranspose(arm, x_d, 6.5, [0.9, 0.8], fr).torque(0, q, qd, None)
        for fr in ("auxiliary", "base")
    ]
    assert us[0] == pytest.approx(us[1], abs=1e-13)
    with pytest.raises(ArmParameterError, match="stiffness_frame"):
        ActiveJacobianTranspose(arm, x_d, 7, [0.9, 0.8], "tool")
