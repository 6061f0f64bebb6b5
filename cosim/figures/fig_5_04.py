"""Fig 5.4: current convergence of the Table 5.1 coil switched on with the armature held
(x = 0, F_ex = 0), through the stand-by resistor Z_x."""

from __future__ import annotations

from ..gallery.figure import FigureData, Panel
from ..gallery.lumped import circuit_of, coil_of, run_curve, time_to
from ..lumped.constants import MU0
from ..thesis_data import values

FIGURE = "5.4"
TITLE = "Current convergence (Table 5.1, armature held)"


def compute(fast: bool = False) -> FigureData:
    v = values("table_5_1")
    dt = 2e-4 if fast else 5e-5
    curve, res = run_curve(
        "Fig 5.4",
        "i (Table 5.1)",
        {"i": "i"},
        run={"stop_time": 0.06, "output_interval": dt, "initial": "zero"},
        coil=coil_of("table_5_1"),
        circuit=circuit_of("table_5_1", activation="none"),
    )
    L = MU0 * v["N"] ** 2 * v["A_eq"] / v["l"]
    i_inf = v["V_sup"] / (v["R_c"] + v["Z_x"])
    tau = time_to(res.time, res.columns["i"], (1 - 0.36787944117144233) * i_inf)
    notes = {
        "L_from_equations_H": L,
        "L_stated_H": v["L"],
        "tau_from_equations_s": L / (v["R_c"] + v["Z_x"]),
        "tau_measured_63pct_s": tau,
        "tau_stated_s": v["tau"],
        "i_final_A": float(res.columns["i"][-1]),
    }
    return FigureData(
        FIGURE, TITLE, "time", "time (ms)", [curve], [Panel("i", "i (mA)", scale=1e3, xscale=1e3)], notes
    )
