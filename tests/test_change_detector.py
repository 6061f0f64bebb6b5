"""The streaming detector and the offline change-time estimate."""

import numpy as np
import pytest

from cosim.lumped.detector import Detector, change_time, glr_statistic
from cosim.lumped.noise import normal


def _brute_glr(window, theta0, sigma):
    # (5.55) literally: every start j of the window, mean of y_j..y_k
    k = len(window)
    return max((k - j) / 2 * (np.mean(window[j:]) - theta0) ** 2 / sigma**2 for j in range(k))


def test_glr_matches_the_definition():
    rng = np.random.default_rng(0)
    for _ in range(50):
        w = rng.normal(0.3, 1.0, rng.integers(1, 30))
        assert glr_statistic(w, 0.1, 0.7) == pytest.approx(_brute_glr(w, 0.1, 0.7), rel=1e-12)


def test_streaming_window_learning_and_latch():
    det = Detector(
        method="glr", M=5, h=30.0, noise_sigma=0.01, theta0="learn", sigma="learn", n_learn=20, seed=4
    )
    clean = [1.0] * 40 + [0.9] * 10
    alarms = [det.sample(k, v) for k, v in enumerate(clean)]
    ys = [1.0 + 0.01 * normal(4, k) for k in range(20)]
    assert det._th == pytest.approx(np.mean(ys), rel=1e-14)
    assert det._sg == pytest.approx(np.std(ys, ddof=1), rel=1e-12)
    first = alarms.index(True)
    assert first >= 40 and all(alarms[first:])
    assert det.t_alarm == pytest.approx(first * 1e-3)
    # the statistic at the alarm sample is the brute-force one over the last M samples
    det2 = Detector(
        method="glr", M=5, h=30.0, noise_sigma=0.01, theta0="learn", sigma="learn", n_learn=20, seed=4
    )
    ys_all = [det2.observe(k, v) for k, v in enumerate(clean)]
    g = _brute_glr(np.array(ys_all[first - 4 : first + 1]), det._th, det._sg)
    assert g >= 30.0 and _brute_glr(np.array(ys_all[first - 5 : first]), det._th, det._sg) < 30.0


def test_threshold_and_quantisation():
    det = Detector(method="threshold", theta0=2.8, threshold=0.12, adc_lsb=0.01)
    assert not det.sample(0, 2.70)  # 2.70 - 2.8 = -0.10
    assert det.sample(1, 2.664)  # quantised to 2.66: 0.14 below, alarm
    assert det.observe(2, 2.6749) == pytest.approx(2.67)


def test_change_time_is_the_argmin_of_5_58():
    rng = np.random.default_rng(1)
    hits = 0
    for _ in range(200):
        y = np.concatenate([rng.normal(0, 1, 60), rng.normal(2.0, 1, 40)])
        hits += abs(change_time(y) - 60) <= 2
    # a 2-sigma shift: the ML estimate is within 2 samples in the large majority of trials
    assert hits > 160
    assert change_time([5, 5, 5, 5, 0, 0]) == 4


def test_threshold_learns_theta0_from_noise_free_samples():
    det = Detector(method="threshold", theta0="learn", sigma="learn", threshold=0.1, n_learn=5)
    assert not any(det.sample(k, 2.0) for k in range(5))
    assert det.sample(5, 1.85) and det.t_alarm == pytest.approx(5e-3)


def test_noise_index_may_be_a_numpy_integer():
    import numpy as np

    from cosim.lumped.noise import normal

    assert normal(3, np.int64(2**62)) == normal(3, 2**62)
