"""Fig 3.3: end-effector path of the active-Jacobian transpose controller (3.8) on the
three-link arm of Table 3.1 with a passive first (torso) joint, K = diag(7, 6),
C22 = 0.9, C33 = 0.8, mu = 1, from q = (30, 40, 50) deg to x_d = (0, 0.46) m.

This module also holds the chapter-3 helpers that Figs 3.4-3.6 share.
"""

from __future__ import annotations

from ..gallery.arm import metric_notes, reach_curve, shipped_run
from ..gallery.figure import FigureData, Panel

FIGURE = "3.3"
TITLE = "End-effector path, active-Jacobian transpose controller"

__all__ = ["FIGURE", "TITLE", "compute", "active", "simple", "ch3_notes"]


def active(fast: bool):
    """The shipped active-Jacobian reach (arm, traj, summary)."""
    return shipped_run("ch3_active", (), fast)


def simple(fast: bool):
    """The simple Jacobian transpose reach with the same K and C (arm, traj, summary)."""
    return shipped_run("ch3_simple", (), fast)


def ch3_notes(s_active: dict, s_simple: dict | None = None) -> dict:
    notes = metric_notes("active_jt", s_active)
    notes["active_jt.passive_joint_change_deg"] = s_active["passive_joint_change_deg"]
    notes["active_jt.passive_joint_peak_change_deg"] = s_active["passive_joint_peak_change_deg"]
    notes["active_jt.identity_3_15_residual"] = s_active["identity_3_15_residual"]
    if s_simple is not None:
        notes.update(metric_notes("simple_jt", s_simple))
        notes["active_straighter_than_simple"] = bool(s_active["straightness"] < s_simple["straightness"])
    return notes


def compute(fast: bool = False) -> FigureData:
    _, traj, s = active(fast)
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time (s)",
        [reach_curve("active JT", traj)],
        [Panel("y_e", "y (m)", x="x_e", xlabel="x (m)", equal_aspect=True)],
        ch3_notes(s),
    )
