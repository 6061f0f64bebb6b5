"""A second dynamics library: every shipped arm's mass matrix, bias forces, Coriolis
matrix and forward dynamics against Pinocchio (Carpentier et al., spatial-vector
algorithms: CRBA, RNEA, ABA), built as a chain of revolute joints about z."""

import numpy as np
import pytest

from cosim.arm_case import DATA, build, load_case

pin = pytest.importorskip("pinocchio", reason="pip install pin (the test extra)")

CASES = sorted(p.stem for p in (DATA / "arm").glob("*.toml"))


def pinocchio_model(arm):
    """The planar chain as a Pinocchio model: joint i about z at the end of link i-1,
    link i's centre of mass at (com_i, 0, 0) in its joint frame, I_zz = I_i (the other
    axes do not enter planar motion), gravity along -y."""
    model = pin.Model()
    parent = 0
    for i in range(arm.n):
        offset = np.array([arm.lengths[i - 1] if i else 0.0, 0.0, 0.0])
        jid = model.addJoint(parent, pin.JointModelRZ(), pin.SE3(np.eye(3), offset), f"q{i + 1}")
        inertia = pin.Inertia(
            float(arm.masses[i]),
            np.array([arm.com[i], 0.0, 0.0]),
            np.diag([1e-3, 1e-3, float(arm.inertias[i])]),
        )
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        parent = jid
    model.gravity = pin.Motion(np.array([0.0, -arm.gravity, 0.0, 0.0, 0.0, 0.0]))
    return model


def states(n, count=20, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield rng.uniform(-np.pi, np.pi, n), rng.normal(0, 2, n), rng.normal(0, 1, n)


def variants(arm):
    """The shipped arm, and the same arm with gravity and off-centre masses (the
    shipped cases are horizontal and mid-link)."""
    from arm import PlanarArm

    yield arm
    yield PlanarArm(
        arm.lengths,
        arm.masses,
        arm.inertias,
        com=arm.lengths * np.linspace(0.2, 0.8, arm.n),
        gravity=9.81,
        passive=arm.passive,
        friction=arm.friction,
    )


@pytest.mark.parametrize("case", CASES)
def test_dynamics_agree_with_pinocchio(case):
    arm0 = build(load_case(DATA / "arm" / f"{case}.toml"))[0]
    for arm in variants(arm0):
        model = pinocchio_model(arm)
        data = model.createData()
        for q, qd, u in states(arm.n):
            H = pin.crba(model, data, q)
            H = np.triu(H) + np.triu(H, 1).T  # CRBA fills the upper triangle
            Hs = np.abs(H).max()
            # agreement to rounding: entries are sums of a few products of O(1) terms
            assert np.abs(arm.mass_matrix(q) - H).max() < 1e-10 * Hs
            b = pin.nonLinearEffects(model, data, q, qd)
            assert np.abs(arm.bias(q, qd) - b).max() < 1e-10 * max(1.0, np.abs(b).max())
            C = pin.computeCoriolisMatrix(model, data, q, qd)
            assert np.abs(arm.coriolis_matrix(q, qd) @ qd - C @ qd).max() < 1e-10 * max(1.0, np.abs(b).max())
            tau = arm.actuated(u) + arm.passive_torque(qd)  # passive joints: friction only
            qdd = pin.aba(model, data, q, qd, tau)
            # H has a condition number up to ~1e5 on the thesis arms: relative to |qdd|
            assert np.abs(arm.acceleration(q, qd, u) - qdd).max() < 1e-10 * np.abs(qdd).max()


def test_a_wrong_model_disagrees():
    # the comparison can fail: a 1 % heavier last link is seen by every quantity
    from arm import PlanarArm

    arm = build(load_case(DATA / "arm" / "ch2_reach.toml"))[0]
    heavy = PlanarArm(arm.lengths, arm.masses * np.r_[np.ones(arm.n - 1), 1.01], arm.inertias)
    model = pinocchio_model(heavy)
    data = model.createData()
    q, qd, u = next(states(arm.n))
    H = pin.crba(model, data, q)
    H = np.triu(H) + np.triu(H, 1).T
    assert np.abs(arm.mass_matrix(q) - H).max() > 1e-6
    assert np.abs(arm.acceleration(q, qd, u) - pin.aba(model, data, q, qd, u)).max() > 1e-6
