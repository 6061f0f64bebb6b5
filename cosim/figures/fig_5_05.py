"""Fig 5.5: magnetic force convergence for several supply voltages (Table 5.1 coil,
armature held, switch-on from zero current). The thesis does not list the voltages;
we use 12, 24, 36 and 48 V."""

from __future__ import annotations

from ..gallery.figure import FigureData, Panel
from ..gallery.lumped import circuit_of, coil_of, run_curve, time_to

FIGURE = "5.5"
TITLE = "Magnetic force for several supply voltages (Table 5.1)"
VOLTAGES = (12.0, 24.0, 36.0, 48.0)


def compute(fast: bool = False) -> FigureData:
    dt = 2e-4 if fast else 5e-5
    curves, notes = [], {}
    for V in VOLTAGES:
        c, res = run_curve(
            "Fig 5.5",
            f"V_sup = {V:g} V",
            {"f_m": "f_m", "i": "i"},
            run={"stop_time": 0.06, "output_interval": dt, "initial": "zero"},
            coil=coil_of("table_5_1"),
            circuit=circuit_of("table_5_1", V_sup=V, activation="none"),
        )
        curves.append(c)
    # time to 90 % of the 12 V system's final force and current, for every voltage
    f_target = float(curves[0].y["f_m"][-1])
    i_target = float(curves[0].y["i"][-1])
    for V, c in zip(VOLTAGES, curves):
        notes[f"t_to_12V_final_force_at_{V:g}V_s"] = time_to(c.x, c.y["f_m"], 0.9 * f_target)
        notes[f"t_to_12V_final_current_at_{V:g}V_s"] = time_to(c.x, c.y["i"], 0.9 * i_target)
    return FigureData(
        FIGURE, TITLE, "time", "time (ms)", curves, [Panel("f_m", "f_m (N)", xscale=1e3)], notes
    )
