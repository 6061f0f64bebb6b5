"""Fig 6.12: current ramp-up during the UL 1034 dynamic tests at 35 in and 39 in
pull-back (``data/scenarios/ul1034_35in.toml``, ``ul1034_39in.toml``: i_sb = 50 mA,
threshold check 120 mV, 95 V). The thesis measured about 20 ms (35 in) and 25 ms (39 in)
for the current to reach i_n = 220 mA; the notes give ours. Lumped model: the opening
gap lowers the inductance, so the lumped current rises faster than measured
(docs/thesis-notes.md, C1)."""

from __future__ import annotations

from ..gallery.figure import Curve, FigureData, Panel
from ..reference import simulate
from ..scenario import load_scenario
from ..thesis_data import DATA, values

FIGURE = "6.12"
TITLE = "Current ramp-up during dynamic strength tests (lumped)"
CASES = (("35 in", "ul1034_35in", "t_ramp_35"), ("39 in", "ul1034_39in", "t_ramp_39"))


def compute(fast: bool = False) -> FigureData:
    from ..commands.demo import I_N, ramp_time

    curves, notes = [], {}
    thesis = values("settings_text")
    for label, name, key in CASES:
        over = ["run.stop_time=0.16"] + (["run.output_interval=2e-4"] if fast else [])
        res = simulate(load_scenario(DATA / "scenarios" / f"{name}.toml", over))
        ta = res.summary["t_activate"]
        keep = res.time >= ta - 0.005
        curves.append(
            Curve(
                f"{label} pull-back",
                res.time[keep] - ta,
                {"i": res.columns["i"][keep], "x": res.columns["x"][keep]},
            )
        )
        notes[f"{label}: t_to_i_n_s"] = ramp_time(res.time, res.columns["i"], ta, I_N)
        notes[f"{label}: thesis_t_to_i_n_s"] = thesis[key]
        notes[f"{label}: held"] = res.summary["held"]
        notes[f"{label}: x_max_m"] = res.summary["x_max"]
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time since activation (ms)",
        curves,
        [Panel("i", "i (mA)", scale=1e3, xscale=1e3), Panel("x", "x (mm)", scale=1e3, xscale=1e3)],
        notes,
    )
