"""Fig 6.8: performance of the detection mechanism - the sampled, noisy sensing voltage
of the lab test (Fig 6.7) around the detection point, the GLR decision function
(h = 50, M = 20) and, for comparison, a plain threshold check at 2 sigma below the
learned mean on the same samples (the thesis's point: the threshold check raises false
alarms on noise drops the GLR ignores). Samples ``y_k = V_sens(k T_s) + sigma n(seed, k)``
with the project's shared noise generator, as the detector FMU and the reference draw
them. Lumped model."""

from __future__ import annotations

import numpy as np

from ..gallery.figure import Curve, FigureData, Panel
from ..lumped.noise import normal
from .fig_6_07 import lab_run

FIGURE = "6.8"
TITLE = "Performance of the detection mechanism (lumped)"
T0, T1 = 0.0, 0.12  # s: window shown
K_SIGMA = 2.0


def compute(fast: bool = False) -> FigureData:
    # no activation: both decision rules see the same drop of V_sens after the step
    res = lab_run(fast, f"run.stop_time={T1}", "run.output_interval=5e-4", "circuit.activation=none")
    from ..scenario import load_scenario
    from .fig_6_07 import SCENARIO

    sc = load_scenario(SCENARIO)
    det = sc["detector"]
    T_s, sig, seed = det["T_s"], det["noise_sigma"], sc["run"]["seed"]
    k = np.arange(int(round(T1 / T_s)) + 1)
    tk = k * T_s
    v = np.interp(tk, res.time, res.columns["V_sens"])  # rows fall on every sample time
    y = v + sig * np.array([normal(seed, int(j)) for j in k])
    n_learn = det["n_learn"]
    theta0, s_hat = float(np.mean(y[:n_learn])), float(np.std(y[:n_learn], ddof=1))
    g = np.interp(tk, res.time, res.columns["g"])
    t_start = sc["load"]["t_start"]
    thr = theta0 - y >= K_SIGMA * s_hat
    after_learning = k >= n_learn
    false_alarms = int(np.sum(thr & after_learning & (tk < t_start)))
    hits = np.nonzero(thr & after_learning & (tk >= t_start))[0]
    show = tk >= T0
    curves = [
        Curve(
            "samples y_k and GLR g_k",
            tk[show],
            {"y": y[show], "g": g[show], "theta0_minus_y_over_sigma": ((theta0 - y) / s_hat)[show]},
        )
    ]
    notes = {
        "t_detect_glr_after_step_s": res.summary["t_detect"] - t_start,
        "threshold_check_sigma": K_SIGMA,
        "threshold_false_alarms_before_step": false_alarms,
        "standby_samples_checked": int(np.sum(after_learning & (tk < t_start))),
        "threshold_first_hit_after_step_s": float(tk[hits[0]] - t_start) if hits.size else None,
        "learned_theta0_V": theta0,
        "learned_sigma_V": s_hat,
    }
    t_alarm = res.summary["t_detect"]
    alarm = ((t_alarm, f"GLR alarm, {1e3 * (t_alarm - t_start):.0f} ms after the step"),) if t_alarm else ()
    step = ((t_start, "load step"),)
    both = step + alarm
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time (ms)",
        curves,
        [
            Panel("y", "sampled V_sens (V)", xscale=1e3, vlines=both),
            Panel(
                "g",
                "GLR g_k",
                xscale=1e3,
                yscale="log",
                hlines=((det["h"], f"h = {det['h']:g}"),),
                vlines=both,
            ),
            Panel(
                "theta0_minus_y_over_sigma",
                "(theta0 - y)/sigma (symlog)",
                xscale=1e3,
                yscale="symlog",
                hlines=((K_SIGMA, f"threshold check: {K_SIGMA:g} sigma"),),
                vlines=both,
            ),
        ],
        notes,
    )
