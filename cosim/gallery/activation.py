"""Shared body of the activation figures (5.24-5.32): the Table 5.4 lock in stand-by,
a step force at ``T_START``, the GLR detector (h = 50, M = 20, 1 ms), an activation
mechanism, restoration at ``i_safe``. The thesis gives neither the noise nor i_safe for
these figures: we use 5 mV noise (learned with theta0 and sigma over 50 samples) and
i_safe = 300 mA (3/4 of the 40 V activation's final current; the nominal current is
120 mA). Why Table 5.4's 80 N cannot be recovered with a current-based restoration:
docs/thesis-notes.md."""

from __future__ import annotations

from ..thesis_data import values
from .lumped import circuit_of, coil_of, run_curve

__all__ = ["activation_run", "activation_figure", "outcome", "T_START", "DETECTOR", "I_SAFE"]

T_START = 0.06  # s: after the 50 ms learning window
I_SAFE = 0.30  # A
NOISE = 0.005  # V


def detector():
    s = values("settings_text")
    return {"method": "glr", "h": s["h"], "M": int(s["M"]), "T_s": s["T_s"], "noise_sigma": NOISE}


DETECTOR = detector


def activation_run(
    figure: str, label: str, F: float, activation: str, fast: bool, stop: float = 0.05, **circ_over
):
    """Run one curve; the x-axis is the time since the force step."""
    dt = 2e-4 if fast else 5e-5
    return run_curve(
        f"Fig {figure}",
        label,
        {"x": "x", "i": "i", "V_sens": "V_sens", "F_ex": "F_ex", "f_m": "f_m", "mode": "mode"},
        t_from=T_START - 0.005,
        run={"stop_time": T_START + stop, "output_interval": dt, "seed": 1},
        coil=coil_of("table_5_4"),
        circuit=circuit_of("table_5_4", activation=activation, i_safe=I_SAFE, **circ_over),
        detector=detector(),
        load={"kind": "step", "F": F, "t_start": T_START},
    )


def outcome(res) -> dict:
    """Scalar results of an activation run."""
    s = res.summary
    return {
        "t_detect_after_step_s": None if s["t_detect"] is None else s["t_detect"] - T_START,
        "t_safe_after_step_s": None if s["t_safe"] is None else s["t_safe"] - T_START,
        "x_max_m": s["x_max"],
        "held": s["held"],
    }


def activation_figure(figure: str, title: str, cases, fast: bool, panels=None):
    """A figure of one curve per case ``(legend, note prefix, F_ex, activation, circuit
    overrides)``; the notes hold each case's :func:`outcome` (and spark energy)."""
    from .figure import FigureData, Panel

    curves, notes = [], {}
    for label, prefix, F, activation, over in cases:
        c, res = activation_run(figure, label, F, activation, fast, **over)
        curves.append(c)
        notes.update({f"{prefix}: {k}": val for k, val in outcome(res).items()})
        if activation == "inductor":
            notes[f"{prefix}: E_spark_J"] = res.summary["E_spark"]
    panels = panels or [
        Panel("x", "x (mm)", scale=1e3, xscale=1e3),
        Panel("i", "i (mA)", scale=1e3, xscale=1e3),
    ]
    return FigureData(figure, title, "time", "time since 5 ms before the step (ms)", curves, panels, notes)
