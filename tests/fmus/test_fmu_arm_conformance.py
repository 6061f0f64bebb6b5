"""The arm FMUs through the lock FMUs' conformance tests (validation, simulate_fmu,
independent instances, exact rollback, misuse and invalid parameters give fmi2Error with
a logged message), plus their DefaultExperiment with default start values."""

import numpy as np
import pytest
import test_fmu_fmi_conformance as conf
from fmpy import simulate_fmu

ARM = ["arm_plant", "arm_controller"]
conf.INPUTS.update(
    {
        "arm_plant": dict(u1=0.01, u2=-0.02, u4=0.001),
        "arm_controller": dict(q1=1.4, q2=0.7, q3=0.9, q4=1.2, qd1=0.1, qd3=-0.2),
    }
)
conf.PARAMS.update({"arm_controller": {}})
conf.PARAMS["arm_plant"] = {"d[4]": 0.7, "passive[1]": True, "mu[1]": 0.3}
INVALID = [
    ("arm_plant", "l[1]", 0.0),
    ("arm_plant", "m[2]", -1.0),
    ("arm_plant", "I[1]", -1e-3),
    ("arm_plant", "n", 9),
    ("arm_plant", "n", 0),
    ("arm_plant", "d[3]", -0.1),
    ("arm_plant", "mu[2]", -1.0),
    ("arm_plant", "rtol", 0.0),
    ("arm_controller", "controller", 8),
    ("arm_controller", "controller", -1),
    ("arm_controller", "K[1]", 0.0),
    ("arm_controller", "R[2]", 0.0),
    ("arm_controller", "C[1]", -1.0),
    ("arm_controller", "update_period", 0.0),
    ("arm_controller", "w2", 1.0),
    ("arm_controller", "eps", 0.0),
    ("arm_controller", "attention", 2),
    ("arm_controller", "l[3]", -0.1),
]


@pytest.fixture
def fmu_paths(arm_fmu_paths):
    return arm_fmu_paths


@pytest.mark.parametrize("name", ARM)
def test_validate_fmu_reports_no_problem(fmu_paths, name):
    conf.test_validate_fmu_reports_no_problem(fmu_paths, name)


@pytest.mark.parametrize("name", ARM)
def test_default_experiment_with_default_start_values(fmu_paths, name):
    res = simulate_fmu(str(fmu_paths[name]))  # what checkers and masters run first
    assert res["time"][-1] == pytest.approx(1.0)
    for col in res.dtype.names:
        assert np.all(np.isfinite(res[col].astype(float))), col
    if name == "arm_controller":  # ICMAR of Section 4.2 with its inputs held at q0
        assert res["n_updates"][-1] >= 99 and np.abs(res["u1"][-1]) > 0


@pytest.mark.parametrize("name", ARM)
def test_simulate_fmu_runs_alone_with_inputs(fmu_paths, name):
    conf.test_simulate_fmu_runs_alone_with_inputs(fmu_paths, name)


@pytest.mark.parametrize("name", ARM)
def test_two_instances_are_independent(fmu_paths, name):
    conf.test_two_instances_are_independent(fmu_paths, name)


@pytest.mark.parametrize(
    "name, controller",
    [
        ("arm_plant", None),
        ("arm_controller", 0),
        ("arm_controller", 1),
        ("arm_controller", 4),
        ("arm_controller", 5),
    ],
)
def test_fmu_state_restores_a_step_exactly(fmu_paths, name, controller):
    saved = dict(conf.PARAMS[name])
    if name == "arm_controller":
        conf.PARAMS[name] = {"controller": controller, "update_period": 2e-3}
    try:
        conf.test_fmu_state_restores_a_step_exactly(fmu_paths, name)
    finally:
        conf.PARAMS[name] = saved


@pytest.mark.parametrize("name", ARM)
def test_calls_out_of_order_are_errors(fmu_paths, name):
    conf.test_calls_out_of_order_are_errors(fmu_paths, name)


@pytest.mark.parametrize("name", ARM)
def test_invalid_value_references_and_nan_inputs(fmu_paths, name):
    conf.test_invalid_value_references_and_nan_inputs(fmu_paths, name)


@pytest.mark.parametrize("name, key, value", INVALID)
def test_invalid_parameters_are_errors(fmu_paths, name, key, value):
    conf.test_invalid_parameters_are_errors(fmu_paths, name, key, value)
