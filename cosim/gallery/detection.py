"""Shared body of the detection figures 5.14-5.17: the Table 5.3 case (shipped as
``data/scenarios/detection_table_5_3.toml``) run once on the reference without a detector;
the detector then replays the noise-free sensing samples ``V_sens(k T_s)`` for every
threshold, window and seed (the detector does not act on the lock here, so one run serves
them all). The detection delay of a run is ``t_alarm - t_hat0``, with ``t_hat0`` the
offline change-time estimate (5.58) on the samples, as the thesis computes it; the delay
after the true onset (the force step) is reported beside it. Alarms before the onset are
false alarms: counted, not averaged.

The thesis gives no noise level. The lumped dip is 1.2 V one sample (1 ms) after the
60 N step, so a few millivolts of noise make every detector fire at the first sample;
the figures therefore show three noise levels, ``NOISE_LEVELS``, where the trade-off
between threshold, window and delay appears."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..lumped.detector import Detector, change_time
from ..reference import simulate
from ..scenario import load_scenario
from ..thesis_data import DATA

__all__ = ["samples", "delays", "SCENARIO", "NOISE_LEVELS"]

NOISE_LEVELS = (0.05, 0.2, 0.5)  # V

SCENARIO = DATA / "scenarios" / "detection_table_5_3.toml"


@lru_cache(maxsize=2)
def samples():
    """(time, V_sens, detector section, onset time) of the Table 5.3 case, sampled at T_s."""
    sc = load_scenario(SCENARIO)
    T_s = sc["detector"]["T_s"]
    sc["run"]["output_interval"] = T_s
    sc["detector"]["method"] = "none"
    res = simulate(sc)
    return res.time, res.columns["V_sens"], dict(sc["detector"]), sc["load"]["t_start"]


def delays(h: float, M: int, seeds, noise: float) -> tuple[float, float, float]:
    """Mean delay (s) after the 5.58 estimate, mean delay after the true onset, and the
    fraction of false alarms (alarms before the onset), over ``seeds``."""
    t, v, det, onset = samples()
    T_s = det["T_s"]
    est, true, false = [], [], 0
    for seed in seeds:
        d = Detector(
            method="glr",
            M=M,
            h=h,
            noise_sigma=noise,
            theta0=det["theta0"],
            sigma=det["sigma"],
            n_learn=det["n_learn"],
            seed=seed,
            T_s=T_s,
        )
        ys = []
        for k, vk in enumerate(v):
            ys.append(d.observe(k, vk))
            if d.sample(k, vk):
                break
        if not d.alarm:
            continue
        if d.t_alarm < onset - 1e-12:
            false += 1
            continue
        # offline estimate on the samples after learning up to the alarm
        k0 = det["n_learn"]
        t_hat0 = (k0 + change_time(np.array(ys[k0:]))) * T_s
        est.append(d.t_alarm - t_hat0)
        true.append(d.t_alarm - onset)
    n = len(list(seeds))
    mean = lambda a: float(np.mean(a)) if a else float("nan")  # noqa: E731
    return mean(est), mean(true), false / n
