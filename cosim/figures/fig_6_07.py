"""Fig 6.7: control strategy approval - the lab weight test of Section 6.3.1 (Table 6.1
lock, i_sb = 15 mA, GLR h = 50, M = 20 at 1 ms, 95 V activation, i_safe = 180 mA) on
``data/scenarios/lab_weights.toml`` (60 N: the thesis does not give the weight).
Lumped model (the monolithic reference; ``selfsense run`` on the same scenario agrees
within 0.5 %, tests/cosim) until the FEM calibration exists."""

from __future__ import annotations

from ..gallery.figure import Curve, FigureData, Panel
from ..reference import simulate
from ..scenario import load_scenario
from ..thesis_data import DATA

FIGURE = "6.7"
TITLE = "Control strategy approval: lab weight test (lumped)"
SCENARIO = DATA / "scenarios" / "lab_weights.toml"


def lab_run(fast: bool, *overrides: str):
    """The lab scenario with overrides; coarser output rows when ``fast``."""
    over = list(overrides) + (["run.output_interval=5e-4"] if fast else [])
    return simulate(load_scenario(SCENARIO, over))


def compute(fast: bool = False) -> FigureData:
    res = lab_run(fast, "run.stop_time=0.2")
    c = res.columns
    curve = Curve("lab test, F_ex = 60 N", res.time, {k: c[k] for k in ("x", "V_sens", "i", "F_ex", "mode")})
    s = res.summary
    notes = {
        "t_detect_after_step_s": s["t_detect"] - 0.1,
        "t_safe_after_step_s": s["t_safe"] - 0.1,
        "x_max_m": s["x_max"],
        "held": s["held"],
        "i_sb_A": s["i_sb"],
    }
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time (ms)",
        [curve],
        [
            Panel("x", "x (mm)", scale=1e3, xscale=1e3),
            Panel("V_sens", "V_sens (V)", xscale=1e3),
            Panel("i", "i (mA)", scale=1e3, xscale=1e3),
            Panel("mode", "mode", xscale=1e3),
        ],
        notes,
    )
