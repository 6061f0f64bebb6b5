"""Fig 4.1: end-effector speed under ICMAR (4.4-4.17, 4.28-4.29) for the joint-space
regulation of the four-link arm of Table 2.3 from (80, 40, 50, 70) deg to
(100, 60, 70, 80) deg, alpha = beta = 5, K = diag(8, 7, 6, 5), C = diag(1, 0.9, 0.8, 0.7),
R* = diag(7, 6, 5, 4).

This module also holds the chapter-4 helpers that Figs 4.2-4.4 share.
"""

from __future__ import annotations

import numpy as np

from ..arm_case import thesis_value
from ..gallery.arm import metric_notes, reach_curve, shipped_run
from ..gallery.figure import FigureData, Panel

FIGURE = "4.1"
TITLE = "End-effector speed under ICMAR"

__all__ = ["FIGURE", "TITLE", "compute", "icmar", "pd", "asymmetry", "ch4_notes"]


def icmar(fast: bool, overrides: tuple = ()):
    """The shipped ICMAR reach (arm, traj, summary)."""
    return shipped_run("ch4_icmar", overrides, fast)


def pd(fast: bool):
    """The joint-space PD reach with the same K and C (arm, traj, summary)."""
    return shipped_run("ch4_pd", (), fast)


def asymmetry(summary: dict, key: str = "peak_fraction") -> float:
    """``|ln(t_accel / t_decel)|`` of a speed profile from its peak fraction f,
    ``|ln(f / (1 - f))|``: 0 for a symmetric bell. ``key`` = "peak_fraction" measures the
    whole movement (speed window of :func:`arm.metrics.movement_window`),
    "bell_peak_fraction" the main bell alone."""
    f = summary[key]
    return float(abs(np.log(f / (1.0 - f)))) if 0 < f < 1 else float("inf")


def ch4_notes(name: str, s: dict) -> dict:
    notes = metric_notes(name, s)
    notes[f"{name}.asymmetry"] = asymmetry(s)
    notes[f"{name}.bell_asymmetry"] = asymmetry(s, "bell_peak_fraction")
    return notes


def compute(fast: bool = False) -> FigureData:
    _, traj, s = icmar(fast)
    notes = ch4_notes("icmar", s)
    notes["thesis_settle_time_s"] = thesis_value("ch4_controller", "settle_time")
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time (s)",
        [reach_curve("ICMAR", traj, quantities=("speed",))],
        [Panel("speed", "end-effector speed (m/s)")],
        notes,
    )
