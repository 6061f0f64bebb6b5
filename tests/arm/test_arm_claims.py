"""The thesis's claims of chapters 2-4, measured on the reproduced figures (fast mode),
and every arm figure's CSV written by ``selfsense reproduce``.

The numbers asserted here are the ones docs/arm.md reports; the bounds leave room for
the coarser fast integration (checked against full size in the slow tests).
"""

import csv
import importlib
import json

import pytest

ARM_FIGURES = [
    "2.3",
    "2.4",
    "2.5",
    "2.6",
    "2.7",
    "2.8",
    "2.9",
    "3.3",
    "3.4",
    "3.5",
    "3.6",
    "4.1",
    "4.2",
    "4.3",
    "4.4",
]


def notes(fig, fast=True):
    chapter, number = fig.split(".")
    return importlib.import_module(f"cosim.figures.fig_{chapter}_{int(number):02d}").compute(fast=fast).notes


def test_every_arm_figure_csv_is_written(cli, tmp_path):
    code, out, err = cli("reproduce", *ARM_FIGURES, "--fast", "--out", tmp_path)
    assert code == 0, err
    for fig in ARM_FIGURES:
        stem = "fig_" + fig.replace(".", "_")
        with open(tmp_path / f"{stem}.csv") as fh:
            rows = list(csv.reader(fh))
        assert rows[0][:2] == ["series", "time"] and len(rows) > 100
        assert (tmp_path / f"{stem}.png").stat().st_size > 5000
        assert json.loads((tmp_path / f"{stem}.json").read_text())


@pytest.mark.parametrize("fig", ["2.3", "2.4", "2.5", "2.6"])
def test_ch2_straightness_improves_as_w2_grows(fig):
    n = notes(fig)
    assert n["straightness_decreases_with_w2"] is True
    # plain JT bends by 4-19 % of the chord; w2 = 0.99 keeps within 0.8 %
    assert n["w2=0.straightness"] > 0.04
    assert n["w2=0.99.straightness"] < 0.008 + 1e-4


def test_ch2_speed_is_not_bell_shaped():
    n = notes("2.9")
    # the peak comes in the first 1 % of the movement; minimum jerk has it at 50 %
    assert n["w2=0.99.accel_decel_ratio"] < 0.02
    assert n["w2=0.99.peak_to_mean"] > 4 * 1.875


def test_ch2_p2_overshoots_with_several_speed_peaks():
    n = notes("2.5")
    assert max(n[f"w2={w:g}.n_peaks"] for w in (0.9, 0.95, 0.99)) >= 2


def test_ch2_damping_changes_the_final_posture():
    assert notes("2.8")["largest_final_joint_difference_deg"] > 10


def test_ch3_passive_joint_recovers_and_active_path_is_straighter():
    n = notes("3.5")
    assert abs(n["active_jt.passive_joint_change_deg"]) < 0.05  # of a 3.7 deg excursion
    assert n["active_jt.passive_joint_peak_change_deg"] > 1
    assert n["active_jt.identity_3_15_residual"] < 1e-6
    assert n["active_straighter_than_simple"] is True
    assert n["active_jt.straightness"] < 0.5 * n["simple_jt.straightness"]
    assert notes("3.6")["active_jt.v_peak"] < notes("3.6")["simple_jt.v_peak"]


def test_ch3_active_controller_converges_faster_by_speed():
    n = notes("3.6")
    # "faster convergence": the speed falls below 2 % of its peak for good at 2.17 s
    # against 4.43 s for the simple controller ...
    assert 2.0 < n["active_jt.movement_end"] < 2.3
    assert 4.3 < n["simple_jt.movement_end"] < 4.6
    # ... while the 2 % distance band is reached later (11.7 s against 6.3 s): the
    # active arm creeps over its last 2 cm below 2 % of its peak speed
    assert n["active_jt.settling_time"] > n["simple_jt.settling_time"] > n["simple_jt.movement_end"]


def test_ch4_icmar_bell_settles_in_about_1_1_s_and_beats_pd():
    n = notes("4.3")
    # the main bell and a rebound of 5.7 % of the peak at 1.43 s (counted over the whole
    # record; the former distance-band window ended before it)
    assert n["icmar.n_peaks"] == 2
    assert 1.0 < n["icmar.settling_time"] < 1.3  # thesis: about 1.1 s (2 % distance)
    assert n["icmar_more_symmetric_than_pd"] is True
    assert n["icmar_straighter_than_pd"] is True
    assert n["icmar.asymmetry"] < 0.5 * n["joint_pd.asymmetry"]
    # measured, against the thesis's "symmetric": the main bell peaks at 62 % of it
    # (minimum jerk: 50 % under the same window); with the rebound the whole movement
    # (to 1.54 s) reads 52 %
    assert 0.59 < n["icmar.bell_peak_fraction"] < 0.64
    assert 0.50 < n["icmar.peak_fraction"] < 0.55
    assert 1.5 < n["icmar.movement_end"] < 1.6


def test_ch4_duality_over_table_4_1():
    n = notes("4.4")
    sets = ("one", "two", "three", "four")
    for s in sets:
        assert 1.1 < n[f"set {s}.settling_time"] < 1.25
    # time symmetry does not depend on the damping: the main bell peaks at 60-62 % of
    # itself for every set of Table 4.1 (spread 0.016, measured)
    fr = [n[f"set {s}.bell_peak_fraction"] for s in sets]
    assert 0.59 < min(fr) and max(fr) < 0.63 and max(fr) - min(fr) < 0.03
    # the least straight set (two) is the one with an early extra peak (3 in all);
    # the others have the main bell and, for one and three, a 5 % rebound
    worst = max(sets, key=lambda s: n[f"set {s}.straightness"])
    assert worst == "two" and n["set two.n_peaks"] == 3
    assert all(n[f"set {s}.n_peaks"] <= 2 for s in sets if s != worst)
