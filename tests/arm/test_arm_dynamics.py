"""Dynamics of the planar arm against independent oracles.

- A recursive Newton-Euler implementation written here from the link free-body
  diagrams (no shared code with arm.dynamics) gives H(q) column by column and the bias;
  both agree to 1e-10 (round-off of O(1) numbers is ~1e-15, so 1e-10 only fails on a
  modelling error).
- Energy is conserved without damping or input (tight DOP853 run): 1e-8 relative.
- dH/dt - 2 C is skew-symmetric, S of (2.3) is skew, dH/dt matches a central difference.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from arm import PlanarArm
from arm.errors import ArmParameterError, ReachError, SingularityError

ARMS = {
    "table_2_3": ([0.3, 0.31, 0.1, 0.1], [1.75, 1.25, 0.3, 0.05], [0.01, 0.01, 0.0002, 0.00002], None),
    "off_centre_5": (
        [0.4, 0.3, 0.25, 0.2, 0.1],
        [2.0, 1.5, 1.0, 0.6, 0.2],
        [0.03, 0.02, 0.01, 0.004, 0.001],
        [0.15, 0.2, 0.05, 0.1, 0.1],
    ),
}


def rnea(arm_params, q, qd, qdd, g=0.0):
    """Planar recursive Newton-Euler inverse dynamics (independent oracle)."""
    l, m, I, c = arm_params
    n = len(l)
    c = [li / 2 for li in l] if c is None else c
    th, w, al = np.cumsum(q), np.cumsum(qd), np.cumsum(qdd)

    def cross_z(z, r):  # z k x r
        return z * np.array([-r[1], r[0]])

    def cross2(a, b):
        return a[0] * b[1] - a[1] * b[0]

    a_o = np.array([0.0, g])  # base accelerates up: gravity
    a_c, e = [], []
    for i in range(n):
        ei = np.array([np.cos(th[i]), np.sin(th[i])])
        e.append(ei)
        a_c.append(a_o + cross_z(al[i], c[i] * ei) - w[i] ** 2 * c[i] * ei)
        a_o = a_o + cross_z(al[i], l[i] * ei) - w[i] ** 2 * l[i] * ei
    f_next, n_next = np.zeros(2), 0.0
    tau = np.zeros(n)
    for i in reversed(range(n)):
        f = f_next + m[i] * a_c[i]
        n_i = n_next + cross2(l[i] * e[i], f_next) + cross2(c[i] * e[i], m[i] * a_c[i]) + I[i] * al[i]
        tau[i] = n_i
        f_next, n_next = f, n_i
    return tau


def make(name, g=0.0):
    l, m, I, c = ARMS[name]
    return PlanarArm(l, m, I, com=c, gravity=g)


@pytest.mark.parametrize("name", list(ARMS))
@pytest.mark.parametrize("g", [0.0, 9.81])
def test_mass_matrix_and_bias_match_newton_euler(name, g):
    arm = make(name, g)
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = rng.uniform(-np.pi, np.pi, arm.n)
        qd = rng.uniform(-3, 3, arm.n)
        zero = np.zeros(arm.n)
        bias = rnea(ARMS[name], q, qd, zero, g)
        H = np.column_stack([rnea(ARMS[name], q, zero, e, 0.0) for e in np.eye(arm.n)])
        assert np.max(np.abs(arm.mass_matrix(q) - H)) < 1e-10
        assert np.max(np.abs(arm.bias(q, qd) - bias)) < 1e-10
        qdd = rng.normal(size=arm.n)
        # forward dynamics inverts the oracle's inverse dynamics
        u = rnea(ARMS[name], q, qd, qdd, g)
        assert np.max(np.abs(arm.acceleration(q, qd, u) - qdd)) < 1e-8


@pytest.mark.parametrize("name", list(ARMS))
def test_skew_symmetry_and_mass_matrix_rate(name):
    arm = make(name)
    rng = np.random.default_rng(3)
    q, qd = rng.uniform(-2, 2, arm.n), rng.uniform(-2, 2, arm.n)
    Hd = arm.mass_matrix_dot(q, qd)
    h = 1e-6  # central difference: error O(h^2) ~ 1e-12 plus round-off ~1e-10
    fd = (arm.mass_matrix(q + h * qd) - arm.mass_matrix(q - h * qd)) / (2 * h)
    assert np.max(np.abs(Hd - fd)) < 1e-7
    N = Hd - 2 * arm.coriolis_matrix(q, qd)
    assert np.max(np.abs(N + N.T)) < 1e-12
    S = arm.skew_matrix(q, qd)
    assert np.max(np.abs(S + S.T)) < 1e-12
    # (1/2 dH/dt + S) qd is the bias of (2.3)
    assert np.max(np.abs((0.5 * Hd + S) @ qd - arm.bias(q, qd))) < 1e-12
    assert np.all(np.linalg.eigvalsh(arm.mass_matrix(q)) > 0)


def test_jacobian_and_its_rate_by_differences():
    arm = make("off_centre_5")
    rng = np.random.default_rng(5)
    q, qd = rng.uniform(-2, 2, arm.n), rng.uniform(-2, 2, arm.n)
    h = 1e-6
    J = np.column_stack(
        [
            (arm.forward_kinematics(q + h * e) - arm.forward_kinematics(q - h * e)) / (2 * h)
            for e in np.eye(arm.n)
        ]
    )
    assert np.max(np.abs(arm.jacobian(q) - J)) < 1e-8
    Jd = (arm.jacobian(q + h * qd) - arm.jacobian(q - h * qd)) / (2 * h)
    assert np.max(np.abs(arm.jacobian_dot(q, qd) - Jd)) < 1e-8
    assert np.allclose(arm.joint_positions(q)[-1], arm.forward_kinematics(q), atol=1e-15)


@pytest.mark.parametrize("g", [0.0, 9.81])
def test_energy_is_conserved_without_damping_or_input(g):
    arm = make("table_2_3", g)
    n = arm.n

    def rhs(t, y):
        return np.concatenate([y[n:], arm.acceleration(y[:n], y[n:], np.zeros(n))])

    y0 = np.concatenate([np.radians([80, 40, 50, 70]), [1.0, -2.0, 3.0, -4.0]])

    def energy(y):
        return arm.kinetic_energy(y[:n], y[n:]) + arm.potential_energy(y[:n])

    sol = solve_ivp(
        rhs, (0, 2.0), y0, method="DOP853", rtol=1e-12, atol=1e-12, t_eval=np.linspace(0, 2.0, 41)
    )
    E = np.array([energy(y) for y in sol.y.T])
    assert sol.success
    assert np.max(np.abs(E - E[0])) / abs(E[0]) < 1e-8

    # the check can fail: the same run with a wrong (halved) bias drifts visibly
    def bad(t, y):
        q, qd = y[:n], y[n:]
        return np.concatenate(
            [qd, np.linalg.solve(arm.mass_matrix(q), -0.5 * arm.bias(q, qd) - 0.5 * arm.gravity_vector(q))]
        )

    sol_bad = solve_ivp(
        bad, (0, 2.0), y0, method="DOP853", rtol=1e-12, atol=1e-12, t_eval=np.linspace(0, 2.0, 41)
    )
    Eb = np.array([energy(y) for y in sol_bad.y.T])
    assert np.max(np.abs(Eb - Eb[0])) / abs(Eb[0]) > 1e-4


def test_passive_joint_has_only_friction():
    arm = PlanarArm([0.3, 0.31, 0.2], [1.75, 1.25, 0.3], [0.01, 0.01, 0.0002], passive=[0], friction=[1.0])
    q, qd = np.radians([30, 40, 50]), np.array([0.5, 0.0, 0.0])
    u = np.array([100.0, 0.0, 0.0])  # a torque asked of the passive joint is dropped
    qdd = arm.acceleration(q, qd, u)
    expected = np.linalg.solve(arm.mass_matrix(q), -arm.bias(q, qd) + np.array([-0.5, 0, 0]))
    assert np.allclose(qdd, expected, rtol=1e-12, atol=1e-12)
    assert arm.active == (1, 2)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(lengths=[0.3, 0.0], masses=[1, 1], inertias=[0.1, 0.1]), "lengths must be > 0"),
        (dict(lengths=[0.3, 0.2], masses=[1, -1], inertias=[0.1, 0.1]), "masses must be > 0"),
        (dict(lengths=[0.3, 0.2], masses=[1], inertias=[0.1, 0.1]), "masses must have 2 values"),
        (dict(lengths=[0.3, 0.2], masses=[1, 1], inertias=[0.1, 0.1], com=[0.1, 0.3]), "com must lie"),
        (
            dict(lengths=[0.3, 0.2], masses=[1, 1], inertias=[0.1, 0.1], passive=[0, 1], friction=[1, 1]),
            "at least one joint",
        ),
    ],
)
def test_bad_parameters_are_clear_errors(kwargs, match):
    with pytest.raises(ArmParameterError, match=match):
        PlanarArm(**kwargs)


def test_reach_and_singularity_checks():
    arm = make("table_2_3")
    with pytest.raises(ReachError, match="reaches from"):
        arm.check_reachable([1.0, 0.0])
    arm.check_reachable([0.0, 0.1])
    with pytest.raises(SingularityError, match="singular"):
        arm.check_regular(np.zeros(4))
    arm.check_regular(np.radians([80, 40, 50, 70]))
    assert issubclass(ReachError, ValueError)
