"""arm_controller FMU against the Python controllers of arm/controllers.py, through raw
FMI calls, at random states."""

import numpy as np
import pytest
from fmu_master import FMICallException, Slave
from scipy.integrate import solve_ivp

from arm import controllers as ctl
from arm.dynamics import PlanarArm
from cosim.arm_system import controller_parameters

TABLE_2_3 = dict(
    lengths=[0.3, 0.31, 0.1, 0.1], masses=[1.75, 1.25, 0.3, 0.05], inertias=[0.01, 0.01, 2e-4, 2e-5]
)
TABLE_3_1 = dict(lengths=[0.3, 0.31, 0.1], masses=[1.75, 1.25, 0.3], inertias=[0.01, 0.01, 2e-4])


def make(kind, gravity=0.0):
    """(arm, controller, x0) of each controller with the thesis's gains."""
    q_d = np.radians([100, 60, 70, 80])
    if kind in ("active_jt", "task_icmar_passive"):
        arm = PlanarArm(**TABLE_3_1, gravity=gravity, passive=(0,), friction=(0.3,))
    elif kind in ("recruiting", "task_icmar"):
        arm = PlanarArm(**TABLE_3_1, gravity=gravity)
    else:
        arm = PlanarArm(**TABLE_2_3, gravity=gravity)
    x_d = np.array([0.0, 0.46]) if arm.n == 3 else np.array([0.2, 0.45])
    x0 = arm.forward_kinematics(np.radians([30, 40, 50]) if arm.n == 3 else np.radians([80, 40, 50, 70]))
    c = {
        "joint_pd": lambda: ctl.JointPD(q_d, [8, 7, 6, 5], [1, 0.9, 0.8, 0.7]),
        "jt": lambda: ctl.JacobianTranspose(arm, x_d, [10, 12], [1.2, 0.5, 0.1, 0.1]),
        "modified_jt": lambda: ctl.ModifiedJacobianTranspose(arm, x_d, 100.0, 0.9, [1.2, 0.5, 0.1, 0.1], x0),
        "active_jt": lambda: ctl.ActiveJacobianTranspose(arm, x_d, [7, 6], [0.9, 0.8]),
        "recruiting": lambda: ctl.RecruitingJacobianTranspose(arm, x_d, [7, 6], [0.3, 0.9, 0.8], x0),
        "icmar": lambda: ctl.ICMAR(arm, q_d, [8, 7, 6, 5], [1, 0.9, 0.8, 0.7], [7, 6, 5, 4], 5.0, 5.0),
        "icmar_abs": lambda: ctl.ICMAR(
            arm, q_d, [8, 7, 6, 5], [1, 0.9, 0.8, 0.7], [7, 6, 5, 4], 5.0, 5.0, attention="abs"
        ),
        "idmar": lambda: ctl.IDMAR(arm, q_d, [8, 7, 6, 5], [1, 0.9, 0.8, 0.7], [7, 6, 5, 4], 5.0, 5.0),
        "task_icmar": lambda: ctl.TaskICMAR(arm, x_d, [7, 6], [0.3, 0.9, 0.8], [0.05] * 3, 5.0, 5.0),
        "task_icmar_passive": lambda: ctl.TaskICMAR(arm, x_d, [7, 6], [0.9, 0.8], [0.05] * 2, 5.0, 5.0),
    }[kind]()
    return arm, c, x0


def _inputs(q, qd):
    d = {f"q{k + 1}": v for k, v in enumerate(q)}
    d.update({f"qd{k + 1}": v for k, v in enumerate(qd)})
    return d


def _torque(s, n):
    return np.array(s.get(*[f"u{k + 1}" for k in range(n)]))


def _states(rng, arm, spread=0.4):
    q0 = np.radians([30, 40, 50]) if arm.n == 3 else np.radians([80, 40, 50, 70])
    return q0 + rng.uniform(-spread, spread, arm.n), rng.uniform(-1.5, 1.5, arm.n)


@pytest.mark.parametrize("kind", ["joint_pd", "jt", "modified_jt", "active_jt", "recruiting"])
@pytest.mark.parametrize("gravity", [0.0, 9.81])
def test_static_controllers_at_random_states(arm_fmu_paths, kind, gravity):
    rng = np.random.default_rng(len(kind) + int(gravity))
    arm, c, x0 = make(kind, gravity)
    for plant_damping in (False, True):
        s = Slave(arm_fmu_paths["arm_controller"], params=controller_parameters(arm, c, x0, plant_damping))
        for _ in range(10):
            q, qd = _states(rng, arm)
            s.set(**_inputs(q, qd))
            ref = arm.actuated(c.torque(0.0, q, qd, np.zeros(0)))
            if plant_damping:
                from cosim.arm_system import joint_damping

                ref = ref + joint_damping(arm, c) * qd
            got = _torque(s, arm.n)
            # same formulas, different operation order: round-off only
            assert np.max(np.abs(got - ref)) <= 1e-12 * max(1.0, np.max(np.abs(ref))), (got, ref)
        if kind == "recruiting":
            assert 0.0 <= s.get("share")[0] <= 1.0
        s.free()


@pytest.mark.parametrize("kind", ["icmar", "icmar_abs", "task_icmar", "task_icmar_passive"])
def test_continuous_regulators_after_one_update(arm_fmu_paths, kind):
    """The gain of the first update acts through the torque states: after one step h
    with the inputs held, a(h) solves da/dt = -G z exactly; the FMU's torque then equals
    the Python controller's with the same a."""
    rng = np.random.default_rng(3)
    arm, c, x0 = make(kind)
    h = 0.004
    for trial in range(3):
        q, qd = _states(rng, arm)
        s = Slave(
            arm_fmu_paths["arm_controller"], params=controller_parameters(arm, c, x0), inputs=_inputs(q, qd)
        )
        c.reset()
        c.update(0.0, q, qd, np.zeros(c.n_aux))
        a0 = np.zeros(c.n_aux)
        assert np.allclose(_torque(s, arm.n), arm.actuated(c.torque(0.0, q, qd, a0)), rtol=0, atol=1e-12)
        s.step(h)
        sol = solve_ivp(
            lambda t, a, q=q, qd=qd: c.aux_rate(t, q, qd, a),
            (0, h),
            a0,
            method="DOP853",
            rtol=1e-13,
            atol=1e-14,
        )
        ref = arm.actuated(c.torque(h, q, qd, sol.y[:, -1]))
        got = _torque(s, arm.n)
        # G agrees to ~1e-9 relative (Riccati solvers); the torque change over h carries it
        assert np.max(np.abs(got - ref)) <= 1e-8 * max(1.0, np.max(np.abs(ref))), (trial, got, ref)
        assert s.get("n_updates")[0] == 1
        s.free()


def test_idmar_samples_and_holds(arm_fmu_paths):
    rng = np.random.default_rng(5)
    arm, c, x0 = make("idmar")
    T = c.update_period
    q, qd = _states(rng, arm)
    s = Slave(
        arm_fmu_paths["arm_controller"], params=controller_parameters(arm, c, x0), inputs=_inputs(q, qd)
    )
    c.reset()
    for k in range(4):  # a sample at every update_period, the torque held in between
        c.update(k * T, q, qd, np.zeros(0))
        ref = arm.actuated(c.torque(k * T, q, qd, np.zeros(0)))
        got = _torque(s, arm.n)
        assert np.max(np.abs(got - ref)) <= 1e-8 * np.max(np.abs(ref)), (k, got, ref)
        s.step(T / 2)
        assert np.array_equal(_torque(s, arm.n), got)  # held (same inputs)
        s.step(T / 2)
        q, qd = _states(rng, arm)
        s.set(**_inputs(q, qd))
    s.free()


def _init_error(path, params, text, inputs=None):
    s = Slave(path, params=params, inputs=inputs, initialize=False)
    with pytest.raises(FMICallException):
        s.fmu.exitInitializationMode()
    assert any(st == 3 and text in m for st, _, m in s.messages), s.messages
    s.fmu.freeInstance()


def test_bad_configurations_are_errors(arm_fmu_paths):
    path = arm_fmu_paths["arm_controller"]
    _init_error(path, {"controller": 1, "x_d": 2.0, "y_d": 0.0}, "reaches from")
    _init_error(path, {"controller": 3}, "active_jt needs passive first joints")
    _init_error(path, {"controller": 6, "passive[2]": True}, "passive joints to be the first ones")
    _init_error(path, {"controller": 7, "d_on": 0.1, "d_full": 0.2}, "d_full < d_on")
    _init_error(path, {"controller": 2, "x_0": 0.3, "y_0": 0.4}, "coincide")


def test_singular_configuration_is_an_error(arm_fmu_paths):
    arm, c, x0 = make("task_icmar")
    s = Slave(
        arm_fmu_paths["arm_controller"],
        params=controller_parameters(arm, c, x0),
        inputs=_inputs([0.3, 0.0, 0.0], [0.0] * 3),
        initialize=False,
    )  # stretched: J* has rank 1
    with pytest.raises(FMICallException):  # the first gain is computed with the initial outputs
        s.fmu.exitInitializationMode()
    assert any(st == 3 and "singular configuration" in m for st, _, m in s.messages), s.messages
    s.fmu.freeInstance()


def test_no_stabilising_solution_is_an_error(arm_fmu_paths):
    # ICMAR over the full state of an arm with a passive joint: the joint's momentum
    # combination (3.15) is conserved whatever the torques (an uncontrollable mode at 0
    # that Q weighs), so the Riccati equation has no stabilising solution
    arm = PlanarArm(**TABLE_3_1, passive=(0,), friction=(0.3,))
    c = ctl.ICMAR(arm, np.radians([30, 40, 50]), [8, 7, 6], [0.0, 0.9, 0.8], [6, 5], 5.0, 5.0)
    s = Slave(
        arm_fmu_paths["arm_controller"],
        params=controller_parameters(arm, c),
        inputs=_inputs(np.radians([35, 40, 50]), [0.0] * 3),
        initialize=False,
    )
    with pytest.raises(FMICallException):
        s.fmu.exitInitializationMode()
    assert any(st == 3 and "Riccati" in m for st, _, m in s.messages), s.messages
    s.fmu.freeInstance()
