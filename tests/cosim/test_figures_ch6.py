"""Figs 6.7, 6.8, 6.9 and 6.12 (lumped) are computed (fast), written, and their headline
numbers are what the physics says."""

import pytest

from cosim import figures
from cosim.gallery.figure import write_figure


@pytest.fixture(scope="module")
def figs():
    return {n: figures.get(n).compute(fast=True) for n in ("6.7", "6.8", "6.9", "6.12")}


@pytest.mark.parametrize("num", ["6.7", "6.8", "6.9", "6.12"])
def test_written(num, figs, tmp_path):
    csv_path, png_path = write_figure(figs[num], tmp_path)
    assert png_path.stat().st_size > 1000 and csv_path.stat().st_size > 100


def test_lab_test_detects_within_two_samples_and_holds(figs):
    n = figs["6.7"].notes
    assert 0 < n["t_detect_after_step_s"] <= 2e-3 and n["held"]
    assert n["i_sb_A"] == pytest.approx(0.015, rel=1e-3)  # Section 6.3.1.2
    n8 = figs["6.8"].notes
    assert n8["t_detect_glr_after_step_s"] == pytest.approx(n["t_detect_after_step_s"])
    assert n8["learned_sigma_V"] == pytest.approx(0.005, rel=0.3)  # 50 samples of 5 mV noise


def test_larger_forces_pull_further(figs):
    n = figs["6.9"].notes
    x = [n[f"F_ex={F:g}: x_max_m"] for F in figures.get("6.9").FORCES]
    assert all(a < b for a, b in zip(x, x[1:]))


def test_ul1034_ramp_times_are_recorded(figs):
    n = figs["6.12"].notes
    for case in ("35 in", "39 in"):
        thesis = n[f"{case}: thesis_t_to_i_n_s"]
        assert 0.1 * thesis < n[f"{case}: t_to_i_n_s"] < thesis
    assert n["35 in: held"]
