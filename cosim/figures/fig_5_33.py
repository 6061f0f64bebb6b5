"""Fig 5.33: current ramp-up by repeated joins of charged supplementary inductors (the
idea behind a boost converter). Table 5.4 coil held at the pole face (L_c = 3.14 H,
R_c = 100 ohm) on the 12 V supply; every ``PERIOD`` a fresh L_s = 0.1 H charged to
i_2 = 0.5 A joins the loop (the previous one is bypassed). Between joins the loop is an
RL circuit with L_c + L_s, solved in closed form; each join uses
``cosim.lumped.reference.junction_current``. The thesis's figure is a schematic; ours is
computed."""

from __future__ import annotations

import numpy as np

from ..gallery.figure import Curve, FigureData, Panel
from ..lumped.coil import CoilParams
from ..lumped.reference import junction_current
from ..thesis_data import values

FIGURE = "5.33"
TITLE = "Sequential inductor joins (Table 5.4 coil held, 0.1 H at 0.5 A every 2 ms)"
PERIOD = 2e-3
JOINS = 10


def _sequence(coil, V, L_s, i_2, rule, n_joins, samples):
    """Current over ``n_joins`` periods; returns (t, i)."""
    L_c = coil.inductance(0.0)
    i = V / (coil.R_c + values("table_5_4")["Z_x"])  # stand-by current before
    ts, ys = [], []
    for j in range(n_joins):
        phi = coil.flux_for_current(i, 0.0)
        _, i = junction_current(coil, phi, np.zeros(0), 0.0, L_s, i_2, rule) if rule else (phi, i)
        tau = (L_c + (L_s if rule else 0.0)) / coil.R_c
        tt = np.linspace(0.0, PERIOD, samples, endpoint=False)
        seg = V / coil.R_c + (i - V / coil.R_c) * np.exp(-tt / tau)
        ts.append(j * PERIOD + tt)
        ys.append(seg)
        i = V / coil.R_c + (i - V / coil.R_c) * np.exp(-PERIOD / tau)
    return np.concatenate(ts), np.concatenate(ys)


def compute(fast: bool = False) -> FigureData:
    v, s = values("table_5_4"), values("settings_text")
    coil = CoilParams(N=float(v["N"]), A_eq=v["A_eq"], l=v["l"], x0=0.0, R_c=v["R_c"], m=v["m"])
    samples = 10 if fast else 50
    curves, notes = [], {}
    for rule, label in (
        (None, "no joins (12 V only)"),
        ("flux", "flux junction"),
        ("energy", "energy junction"),
    ):
        t, i = _sequence(coil, v["V_sup"], s["L_s"], s["i_2"], rule, JOINS, samples)
        curves.append(Curve(label, t, {"i": i}))
        notes[f"{label}: i after {JOINS} periods_A"] = float(i[-1])
    return FigureData(
        FIGURE, TITLE, "time", "time (ms)", curves, [Panel("i", "i (mA)", scale=1e3, xscale=1e3)], notes
    )
