"""Shared body of Figs 5.6-5.8: the sensing voltage after a step force detaches the
armature of the Table 5.1 coil (no detector, no activation)."""

from __future__ import annotations

import numpy as np

from .figure import FigureData, Panel
from .lumped import circuit_of, coil_of, run_curve

__all__ = ["sensing_figure", "T_START"]

T_START = 0.01  # s, time of the step


def sensing_figure(figure: str, title: str, cases, fast: bool) -> FigureData:
    """``cases``: (legend, coil overrides, circuit overrides, F_ex) per curve."""
    dt = 2e-4 if fast else 5e-5
    curves, notes = [], {}
    for label, coil_over, circ_over, F in cases:
        c, res = run_curve(
            f"Fig {figure}",
            label,
            {"V_sens": "V_sens", "x": "x", "i": "i"},
            run={"stop_time": 0.04, "output_interval": dt},
            coil=coil_of("table_5_1", **coil_over),
            circuit=circuit_of("table_5_1", activation="none", **circ_over),
            load={"kind": "step", "F": F, "t_start": T_START},
        )
        curves.append(c)
        v0 = float(c.y["V_sens"][0])
        notes[f"{label}: V_sb_V"] = v0
        notes[f"{label}: largest dip_V"] = float(v0 - np.min(c.y["V_sens"]))
        notes[f"{label}: f_m standby_N"] = float(res.columns["f_m"][0])
    return FigureData(
        figure,
        title,
        "time",
        "time (ms)",
        curves,
        [Panel("V_sens", "V_sens (V)", xscale=1e3), Panel("x", "x (mm)", scale=1e3, xscale=1e3)],
        notes,
    )
