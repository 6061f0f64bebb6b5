"""The arm system co-simulated from its two FMUs (arm_plant + arm_controller, the
system description of cosim/arm_system.py, the master of tests/fmus/arm_master.py)
against the Python reference (``selfsense arm run``: arm.simulate, LSODA at rtol 1e-8)
for every controller and every shipped arm case.

Tolerances (the issue's): joint angles within 1e-3 rad, end-effector path within
0.5 mm, settling time, path straightness and speed-peak time within 2 %. The coupling
holds the torques over a communication step (first order in H, measured below); the
plant integrates at rtol 1e-10, so the error is the coupling's.
"""

from functools import lru_cache

import numpy as np
import pytest

from arm import metrics
from arm_master import cosimulate_arm
from cosim.arm_case import DATA, build, load_case, run_case
from cosim.arm_system import system_from_case

# every shipped case, plus the controllers no case ships by default (idmar, w2 > 0)
CASES = [("ch2_reach", ()), ("ch2_reach", ("controller.w2=0.9",)), ("ch3_simple", ()), ("ch3_active", ()),
         ("ch4_pd", ()), ("ch4_icmar", ()), ("ch4_icmar", ('controller.kind="idmar"',)),
         ("future_recruiting", ()), ("future_task_icmar", ()), ("future_task_icmar_full", ())]
H = 2.5e-4  # communication step, s: a quarter of the output interval
METRICS = ("settling_time", "straightness", "t_peak")


@lru_cache(maxsize=None)
def reference(name, overrides, stop=None):
    extra = (f"run.stop_time={stop}",) if stop else ()
    case = load_case(DATA / "arm" / f"{name}.toml", list(overrides) + list(extra))
    arm, traj, summary = run_case(case)
    return case, arm, traj, summary


def fmu_metrics(case, arm, t, rec):
    """Reach metrics of the co-simulated run, computed like the reference's."""
    _, _, _, x_d, _ = build(case)
    a = np.array([arm.jacobian(q) @ qdd + arm.jacobian_dot(q, qd) @ qd
                  for q, qd, qdd in zip(rec["q"], rec["qd"], rec["qdd"])])
    return metrics.reach_metrics(t, rec["x"], rec["v"], x_d, case["run"]["settle_tol"], a)


def compare(arm_fmu_paths, name, overrides, h, stop=None):
    case, arm, traj, summary = reference(name, overrides, stop)
    dt = case["run"]["output_interval"]
    t, rec = cosimulate_arm(arm_fmu_paths, system_from_case(case), h, every=int(round(dt / h)))
    assert np.allclose(t, traj.t, rtol=0, atol=1e-9)
    err_q = float(np.abs(rec["q"] - traj.q).max())
    err_x = float(np.hypot(*(rec["x"] - traj.x).T).max())
    return case, arm, summary, t, rec, err_q, err_x


@pytest.mark.parametrize("name, overrides", [("ch4_icmar", ()), ("ch3_active", ()), ("ch2_reach", ())])
def test_first_second_of_a_reach(arm_fmu_paths, name, overrides):
    """Coarse twin of the full comparison: the first second of three reaches."""
    *_, err_q, err_x = compare(arm_fmu_paths, name, overrides, H, stop=1.0)
    assert err_q < 1e-3 and err_x < 0.5e-3, (err_q, err_x)


@pytest.mark.slow
@pytest.mark.parametrize("name, overrides", CASES)
def test_whole_reach_against_the_reference(arm_fmu_paths, name, overrides):
    case, arm, summary, t, rec, err_q, err_x = compare(arm_fmu_paths, name, overrides, H)
    assert err_q < 1e-3 and err_x < 0.5e-3, (err_q, err_x)
    got = fmu_metrics(case, arm, t, rec)
    for key in METRICS:
        assert got[key] == pytest.approx(summary[key], rel=0.02), (key, got[key], summary[key])


def test_error_is_first_order_in_the_communication_step(arm_fmu_paths):
    """Torques held over a step: the error halves with H (slope of log error vs log H)."""
    hs = np.array([1e-3, 5e-4, 2.5e-4])
    errs = np.array([compare(arm_fmu_paths, "ch4_pd", (), h, stop=1.0)[-2] for h in hs])
    slope = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert 0.9 < slope < 1.1, (slope, errs)
