"""Full-size runs: the fast figures agree with full resolution, and IDMAR runs as a case."""

import importlib
import json

import pytest

from cosim.arm_case import DATA


def notes(fig, fast):
    chapter, number = fig.split(".")
    return importlib.import_module(f"cosim.figures.fig_{chapter}_{int(number):02d}").compute(fast=fast).notes


pytestmark = pytest.mark.slow


@pytest.mark.parametrize(
    "fig, keys",
    [
        ("2.3", ["w2=0.straightness", "w2=0.99.straightness", "w2=0.9.settling_time"]),
        ("3.5", ["active_jt.straightness", "simple_jt.straightness", "simple_jt.settling_time"]),
        (
            "4.3",
            [
                "icmar.settling_time",
                "icmar.t_peak",
                "icmar.straightness",
                "icmar.peak_to_mean",
                "joint_pd.straightness",
            ],
        ),
        (
            "4.4",
            ["set two.straightness", "set four.settling_time", "spearman_straightness_vs_peak_to_mean_gap"],
        ),
    ],
)
def test_fast_figures_match_full_size(fig, keys):
    fast, full = notes(fig, fast=True), notes(fig, fast=False)
    for k in keys:
        # fast: 2 ms samples, rtol 1e-6, gains every 20 ms; the metrics move < 2 %
        assert fast[k] == pytest.approx(full[k], rel=0.02), k


def test_idmar_case_runs_and_settles_like_icmar(cli, tmp_path):
    code, _, err = cli(
        "arm",
        "run",
        DATA / "arm" / "ch4_icmar.toml",
        "--out",
        tmp_path,
        "--set",
        "controller.kind=idmar",
        "--set",
        "controller.update_period=0.01",
    )
    assert code == 0, err
    s = json.loads((tmp_path / "summary.json").read_text())
    full = notes("4.1", fast=False)
    # the bell and its small rebound at 1.43 s, like ICMAR's (counted over the whole
    # record since the speed-window metrics; formerly 1 peak)
    assert s["n_peaks"] == full["icmar.n_peaks"] == 2
    assert s["settling_time"] == pytest.approx(full["icmar.settling_time"], rel=0.05)
    assert s["bell_peak_fraction"] == pytest.approx(full["icmar.bell_peak_fraction"], rel=0.05)


def test_time_varying_riccati_gives_an_earlier_more_symmetric_bell():
    # thesis notes, 10 (full size: main bell 0.535 ending at 1.11 s against 0.616 and
    # 1.31 s for the frozen gain); fast mode, stopped at 1.8 s (after the movement)
    from cosim.arm_case import FAST, load_case, run_case

    sets = list(FAST) + ["run.stop_time=1.8"]
    s = {
        ric: run_case(load_case(DATA / "arm" / "ch4_icmar.toml", sets + [f"controller.riccati={ric}"]))[2]
        for ric in ("frozen", "time-varying")
    }
    assert s["time-varying"]["bell_peak_fraction"] == pytest.approx(0.535, abs=0.02)
    assert s["time-varying"]["bell_end"] == pytest.approx(1.11, abs=0.03)
    assert s["frozen"]["bell_peak_fraction"] > s["time-varying"]["bell_peak_fraction"] + 0.05
    assert s["time-varying"]["straightness"] < s["frozen"]["straightness"]
