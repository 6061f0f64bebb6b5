"""``selfsense arm run``: outputs, shipped cases and clear errors for bad cases."""

import json

import numpy as np
import pytest

from cosim.arm_case import DATA, load_case
from cosim.results import read_results

CASES = sorted(p.stem for p in (DATA / "arm").glob("*.toml"))


def test_every_shipped_case_loads():
    assert {
        "ch2_reach",
        "ch3_active",
        "ch3_simple",
        "ch4_icmar",
        "ch4_pd",
        "future_task_icmar",
        "future_recruiting",
    } <= set(CASES)
    for name in CASES:
        case = load_case(DATA / "arm" / f"{name}.toml")
        assert len(case["start"]["q0"]) == len(case["arm"]["lengths"])


def test_references_read_the_thesis_tables():
    case = load_case(DATA / "arm" / "ch2_reach.toml")
    assert case["arm"]["lengths"] == [0.3, 0.31, 0.1, 0.1]  # Table 2.3
    assert case["arm"]["inertias"] == [0.01, 0.01, 0.0002, 0.00002]
    assert case["start"]["q0"] == [80.0, 40.0, 50.0, 70.0]  # Table 2.1
    assert case["controller"]["C"] == [1.2, 0.5, 0.1, 0.1]  # Table 2.2, set one
    c3 = load_case(DATA / "arm" / "ch3_simple.toml")
    assert c3["controller"]["C"] == [1.0, 0.9, 0.8]  # [mu, C22, C33]


def test_arm_run_writes_results_summary_and_plots(cli, tmp_path):
    out = tmp_path / "reach"
    code, stdout, err = cli(
        "arm",
        "run",
        DATA / "arm" / "ch2_reach.toml",
        "--out",
        out,
        "--set",
        "controller.w2=0.9",
        "--set",
        "run.stop_time=1.0",
        "--set",
        "run.output_interval=0.002",
    )
    assert code == 0, err
    assert "straightness" in stdout
    res = read_results(out / "results.csv")
    assert list(res)[:1] == ["time"]
    assert {"q1", "qd4", "u4", "x_e", "y_e", "speed"} <= set(res)
    assert res["time"][-1] == pytest.approx(1.0)
    s = json.loads((out / "summary.json").read_text())
    assert s["controller"] == "modified_jt" and s["overrides"] == [
        "controller.w2=0.9",
        "run.stop_time=1.0",
        "run.output_interval=0.002",
    ]
    assert 0 < s["straightness"] < 0.1
    for png in ("path.png", "speed.png", "joints.png"):
        assert (out / png).stat().st_size > 1000
    assert not list(out.glob("*.part"))


def test_jt_run_reports_the_stability_checks(cli, tmp_path):
    code, _, err = cli(
        "arm",
        "run",
        DATA / "arm" / "ch2_reach.toml",
        "--out",
        tmp_path,
        "--set",
        "controller.kind=jt",
        "--set",
        "controller.k=10",
        "--set",
        "run.stop_time=1.0",
        "--set",
        "run.output_interval=0.002",
    )
    assert code == 0, err
    s = json.loads((tmp_path / "summary.json").read_text())
    assert {"cond_2_8_fraction", "cond_2_9_b", "damping_bound_satisfied"} <= set(s)
    assert s["h_form"] == "corrected"


def test_actuator_keys_limit_the_torque(cli, tmp_path):
    code, _, err = cli(
        "arm",
        "run",
        DATA / "arm" / "ch2_reach.toml",
        "--out",
        tmp_path,
        "--set",
        "actuator.u_max=[0.05]",
        "--set",
        "run.stop_time=0.5",
        "--set",
        "run.output_interval=0.002",
    )
    assert code == 0, err
    res = read_results(tmp_path / "results.csv")
    u = np.column_stack([res[f"u{j}"] for j in range(1, 5)])
    assert np.abs(u).max() == pytest.approx(0.05)  # the limit is reached and held


def test_sensor_noise_keys_are_reproducible(cli, tmp_path):
    sets = [
        "--set",
        "actuator.noise_q=0.05",
        "--set",
        "actuator.noise_qd=0.5",
        "--set",
        "run.stop_time=0.3",
        "--set",
        "run.output_interval=0.002",
    ]
    outs = []
    for name, seed in (("a", 1), ("b", 1), ("c", 2)):
        code, _, err = cli(
            "arm",
            "run",
            DATA / "arm" / "ch2_reach.toml",
            "--out",
            tmp_path / name,
            *sets,
            "--set",
            f"actuator.seed={seed}",
        )
        assert code == 0, err
        outs.append(read_results(tmp_path / name / "results.csv")["u1"])
    assert np.array_equal(outs[0], outs[1]) and not np.array_equal(outs[0], outs[2])


def _case(tmp_path, text):
    src = (DATA / "arm" / "ch2_reach.toml").read_text()
    p = tmp_path / "bad.toml"
    p.write_text(src.replace('"../thesis/', f'"{DATA / "thesis"}/') + text)
    return p


@pytest.mark.parametrize(
    "sets, words",
    [
        (["target.x_d=[1.0, 0.5]"], ["target.x_d", "reaches from 0 m to 0.81 m"]),
        (["arm.lengths=[0.3, 0.0, 0.1, 0.1]"], ["arm.lengths", "> 0"]),
        (["start.q0=[0.0, 0.0, 0.0, 0.0]"], ["start.q0", "singular"]),
        (["start.q0=[10.0, 20.0]"], ["start.q0", "4 angles"]),
        (["controller.kind=icmar"], ["target.q_d", "missing"]),
        (["controller.w2=1.0"], ["controller.w2", "< 1"]),
        (["controller.bogus=1"], ["controller.bogus", "known key"]),
        (
            [
                "controller.kind=icmar",
                "target.q_d=[100.0, 60.0, 70.0, 80.0]",
                "controller.K=[8.0]",
                "controller.R=[7.0]",
                "actuator.sample_time=0.01",
            ],
            ["actuator.sample_time", "idmar"],
        ),
        (["controller.riccati=sometimes"], ["controller.riccati"]),
        (['arm.masses="nofile.toml#m_*"'], ["arm.masses", "no file"]),
        (['arm.masses="' + str(DATA / "thesis" / "table_2_3.toml") + '#l_*"'], ["arm.masses", "expected kg"]),
    ],
)
def test_bad_cases_exit_2_naming_the_key(cli, tmp_path, sets, words):
    argv = ["arm", "run", DATA / "arm" / "ch2_reach.toml", "--out", tmp_path / "o"]
    for s in sets:
        argv += ["--set", s]
    code, out, err = cli(*argv)
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    for w in words:
        assert w in err, err
    assert not (tmp_path / "o" / "results.csv").exists()


def test_zero_link_length_in_the_file_names_the_file(cli, tmp_path):
    p = tmp_path / "zero.toml"
    p.write_text(
        (DATA / "arm" / "ch4_pd.toml")
        .read_text()
        .replace('"../thesis/table_2_3.toml#l_*"', "[0.3, 0.31, 0.0, 0.1]")
        .replace('"../thesis/', f'"{DATA / "thesis"}/')
    )
    code, _, err = cli("arm", "run", p, "--out", tmp_path / "o")
    assert code == 2 and str(p) in err and "arm.lengths" in err


def test_divergence_is_reported_not_silent():
    from arm import DivergenceError, PlanarArm, simulate
    from arm.controllers import Controller

    class PositiveFeedback(Controller):  # pumps energy in: the rates grow without bound
        def torque(self, t, q, qd, a):
            return 5.0 * qd + 0.1

    a = PlanarArm([0.3, 0.31], [1.75, 1.25], [0.01, 0.01])
    with pytest.raises(DivergenceError, match="diverged"):
        simulate(a, PositiveFeedback(), [0.5, 0.5], 60.0, 0.01)


def test_a_stiff_runaway_run_stops_within_its_budget():
    from arm import DivergenceError, PlanarArm, simulate
    from arm.controllers import JacobianTranspose

    a = PlanarArm([0.3, 0.31], [1.75, 1.25], [0.01, 0.01])
    ctrl = JacobianTranspose(a, [0.2, 0.3], 1e5, [0.0, 0.0])  # undamped and stiff
    with pytest.raises(DivergenceError, match="evaluations"):
        simulate(a, ctrl, [0.5, 0.5], 1.0, 0.01, max_evals=2_000)


def test_thesis_tables_follow_the_project_format():
    import tomllib

    names = [
        "table_2_1",
        "table_2_2",
        "table_2_3",
        "table_3_1",
        "table_4_1",
        "ch2_controller",
        "ch3_controller",
        "ch4_controller",
    ]
    for name in names:
        with open(DATA / "thesis" / f"{name}.toml", "rb") as fh:
            t = tomllib.load(fh)
        assert t["source"].startswith(("Table", "Section")) and t["title"]
        for key, entry in t.items():
            if isinstance(entry, dict):
                assert set(entry) == {"value", "unit", "doc"}, (name, key)
    # Table 2.3 and 3.1 share links 1-2 (the thesis's arm); Table 3.1's link 3 is 0.2 m
    from cosim.arm_case import thesis_value

    assert thesis_value("table_3_1", "l_*") == [0.3, 0.31, 0.2]
    assert thesis_value("table_2_3", "m_*")[:3] == thesis_value("table_3_1", "m_*")


def test_arm_command_help(cli, capsys):
    code, out, _ = cli("arm")  # no sub-command: help, user error
    assert code == 2 and "run" in out
    with pytest.raises(SystemExit) as exc:
        cli("arm", "run", "--help")
    assert exc.value.code == 0
    assert "--set KEY=VALUE" in capsys.readouterr().out
