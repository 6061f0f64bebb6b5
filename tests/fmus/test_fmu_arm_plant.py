"""arm_plant FMU against arm/dynamics.py (the Python reference), through raw FMI calls."""

import numpy as np
import pytest
from fmu_master import FMICallException, Slave
from scipy.integrate import solve_ivp

from arm.dynamics import PlanarArm

N_MAX = 8


def _random_arm(rng, n, passive=()):
    l = rng.uniform(0.05, 0.4, n)
    return PlanarArm(
        l,
        rng.uniform(0.05, 2.0, n),
        rng.uniform(0.0, 0.02, n),
        com=l * rng.uniform(0.1, 0.9, n),
        gravity=rng.choice([0.0, 9.81]),
        passive=passive,
        friction=rng.uniform(0.0, 1.0, len(passive)),
    )


def plant_params(arm, q0, qd0, d=None):
    """FMU parameters of a :class:`PlanarArm` with initial state and joint damping d."""
    n = arm.n
    p = {"n": n, "gravity": arm.gravity}
    for k in range(n):
        p.update(
            {
                f"l[{k + 1}]": arm.lengths[k],
                f"m[{k + 1}]": arm.masses[k],
                f"I[{k + 1}]": arm.inertias[k],
                f"c[{k + 1}]": arm.com[k],
                f"q0[{k + 1}]": q0[k],
                f"qd0[{k + 1}]": qd0[k],
                f"passive[{k + 1}]": k in arm.passive,
                f"d[{k + 1}]": 0.0 if d is None else d[k],
            }
        )
    for j, k in enumerate(arm.passive):
        p[f"mu[{k + 1}]"] = arm.friction[j]
    return p


def reference_qdd(arm, q, qd, u, d):
    """Forward dynamics with the plant's extra joint damping -d qd."""
    return np.linalg.solve(
        arm.mass_matrix(q), arm.actuated(u) + arm.passive_torque(qd) - d * qd - arm.bias(q, qd)
    )


@pytest.mark.parametrize("n", [1, 2, 3, 4, 8])
def test_forward_dynamics_at_random_states(arm_fmu_paths, n):
    rng = np.random.default_rng(100 + n)
    for trial in range(8):
        passive = (
            tuple(sorted(rng.choice(n, size=rng.integers(0, n), replace=False).tolist())) if n > 1 else ()
        )
        arm = _random_arm(rng, n, passive)
        q, qd = rng.uniform(-np.pi, np.pi, n), rng.uniform(-3, 3, n)
        u, d = rng.uniform(-2, 2, n), rng.uniform(0, 1, n)
        s = Slave(
            arm_fmu_paths["arm_plant"],
            params=plant_params(arm, q, qd, d),
            inputs={f"u{k + 1}": u[k] for k in range(n)},
        )
        got = np.array(s.get(*[f"qdd{k + 1}" for k in range(n)]))
        ref = reference_qdd(arm, q, qd, u, d)
        # same formulas, different summation order: round-off only (1e-10 of the scale)
        assert np.max(np.abs(got - ref)) <= 1e-10 * max(1.0, np.max(np.abs(ref))), (trial, got, ref)
        x = np.array(s.get("x_e", "y_e"))
        v = np.array(s.get("vx_e", "vy_e"))
        assert np.allclose(x, arm.forward_kinematics(q), rtol=0, atol=1e-14)
        assert np.allclose(v, arm.end_velocity(q, qd), rtol=0, atol=1e-13)
        unused = s.get(*[f"q{k + 1}" for k in range(n, N_MAX)])
        assert all(x == 0.0 for x in unused)
        s.free()


def _run(path, params, u_of_t, n, stop, h):
    s = Slave(path, params=params, inputs={f"u{k + 1}": u_of_t(0.0)[k] for k in range(n)})
    names = [f"q{k + 1}" for k in range(n)] + [f"qd{k + 1}" for k in range(n)]
    steps = int(round(stop / h))
    out = [s.get(*names)]
    for j in range(steps):
        s.step(h)
        t = (j + 1) * h
        s.set(**{f"u{k + 1}": u_of_t(t)[k] for k in range(n)})
        out.append(s.get(*names))
    s.free()
    return np.array(out)


@pytest.mark.parametrize("case", ["thesis4", "passive3", "gravity8"])
def test_open_loop_trajectory_matches_scipy(arm_fmu_paths, case):
    rng = np.random.default_rng(7)
    if case == "thesis4":  # Table 2.3 arm, the stiff distal damping of Section 4.2
        arm = PlanarArm([0.3, 0.31, 0.1, 0.1], [1.75, 1.25, 0.3, 0.05], [0.01, 0.01, 2e-4, 2e-5])
        d = np.array([1.0, 0.9, 0.8, 0.7])
    elif case == "passive3":
        arm = PlanarArm(
            [0.3, 0.31, 0.1], [1.75, 1.25, 0.3], [0.01, 0.01, 2e-4], passive=(0,), friction=(0.3,)
        )
        d = np.array([0.0, 0.9, 0.8])
    else:
        arm = _random_arm(rng, 8)
        arm = PlanarArm(arm.lengths, arm.masses, arm.inertias, arm.com, gravity=9.81)
        d = np.full(8, 0.05)
    n = arm.n
    q0, qd0 = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    u0 = rng.uniform(-0.5, 0.5, n)
    H, stop = 1e-2, 1.0
    steps = int(round(stop / H))

    def u_of_t(t):  # torques held over each communication step (piecewise constant)
        return u0 * np.cos(3.0 * t)

    got = _run(arm_fmu_paths["arm_plant"], plant_params(arm, q0, qd0, d), u_of_t, n, stop, H)
    y = np.concatenate([q0, qd0])
    ref = [y]
    for j in range(steps):
        u = u_of_t(j * H)
        sol = solve_ivp(
            lambda t, y, u=u: np.concatenate([y[n:], reference_qdd(arm, y[:n], y[n:], u, d)]),
            (j * H, (j + 1) * H),
            y,
            method="DOP853",
            rtol=1e-12,
            atol=1e-13,
        )
        y = sol.y[:, -1]
        ref.append(y)
    ref = np.array(ref)
    # FMU at rtol 1e-10 (atol 1e-12) against DOP853 at 1e-12 over 100 steps: 1e-8 leaves
    # room for the accumulated local errors, far below any co-simulation error
    assert np.max(np.abs(got - ref)) < 1e-8


def test_communication_step_does_not_change_a_held_input_run(arm_fmu_paths):
    arm = PlanarArm([0.3, 0.31, 0.1, 0.1], [1.75, 1.25, 0.3, 0.05], [0.01, 0.01, 2e-4, 2e-5])
    p = plant_params(arm, [1.4, 0.7, 0.9, 1.2], [0.0] * 4, [1.0, 0.9, 0.8, 0.7])
    const = lambda t: np.array([0.1, -0.05, 0.01, 0.002])  # noqa: E731
    a = _run(arm_fmu_paths["arm_plant"], p, const, 4, 0.5, 1e-3)[::100]
    b = _run(arm_fmu_paths["arm_plant"], p, const, 4, 0.5, 1e-1)
    assert np.max(np.abs(a - b)) < 1e-9  # only the solver's tolerance


def _expect_init_error(path, params, text):
    s = Slave(path, params=params, initialize=False)
    with pytest.raises(FMICallException):
        s.fmu.exitInitializationMode()
    assert any(st == 3 and text in m for st, _, m in s.messages), s.messages
    s.fmu.freeInstance()


def test_cross_parameter_errors(arm_fmu_paths):
    path = arm_fmu_paths["arm_plant"]
    _expect_init_error(path, {"c[2]": 0.5}, "c[2] = 0.5 must lie on the link")
    _expect_init_error(
        path, {"n": 2, "passive[1]": True, "passive[2]": True}, "at least one must be actuated"
    )
