"""Fig 2.3: end-effector paths towards P_1 and speed profiles for damping set one of
Table 2.2 under the modified Jacobian transpose controller (2.37), k w1 = 10 N/m, for
the line-spring weights w2 of ``data/thesis/ch2_controller.toml`` (w2 = 0 is plain JT).

This module also holds the chapter-2 helpers that Figs 2.4-2.9 share.
"""

from __future__ import annotations

import numpy as np

from ..arm_case import thesis_value
from ..gallery.arm import metric_notes, reach_curve, shipped_run, table_ref
from ..gallery.figure import FigureData, Panel

FIGURE = "2.3"
TITLE = "Paths towards P_1 and speed profiles, damping set one"

__all__ = ["FIGURE", "TITLE", "compute", "family", "ch2_run", "w2_label"]


def ch2_run(point: str, c_set: str, w2: float, fast: bool):
    """The shipped chapter-2 reach towards ``point`` of Table 2.1 with damping ``c_set``
    of Table 2.2 and line weight ``w2``; returns (arm, traj, summary)."""
    return shipped_run(
        "ch2_reach",
        (
            f"target.x_d={table_ref('table_2_1', point)}",
            f"controller.C={table_ref('table_2_2', c_set)}",
            f"controller.w2={float(w2)!r}",
        ),
        fast,
    )


def w2_label(w2: float) -> str:
    return "JT (w2 = 0)" if w2 == 0 else f"w2 = {w2:g}"


def family(figure: str, title: str, point: str, c_set: str, fast: bool) -> FigureData:
    """Paths and speeds for every w2 of the sweep (Figs 2.3-2.6)."""
    curves, notes = [], {}
    sweep = thesis_value("ch2_controller", "w2_sweep")
    straight = []
    for w2 in sweep:
        _, traj, s = ch2_run(point, c_set, w2, fast)
        curves.append(reach_curve(w2_label(w2), traj))
        notes.update(metric_notes(f"w2={w2:g}", s))
        straight.append(s["straightness"])
    notes["straightness_decreases_with_w2"] = bool(np.all(np.diff(straight) < 0))
    panels = [
        Panel("y_e", "y (m)", x="x_e", xlabel="x (m)", equal_aspect=True),
        Panel("speed", "end-effector speed (m/s)"),
    ]
    return FigureData(figure, title, "time", "time (s)", curves, panels, notes)


def compute(fast: bool = False) -> FigureData:
    return family(FIGURE, TITLE, "P_1", "c_set_one", fast)
