"""Agreement of the co-simulation with the monolithic reference with the suppression
element across the coil (none, freewheel diode, 3 V clamp), at three communication steps.

    PYTHONPATH=. python benchmarks/cosim_suppression.py

The 16 N separation from contact through 1100 ohm of
``tests/cosim/test_cosim_suppression.py`` (V_sens falls to -13.8 V without an element).
Prints, per element and step H: the largest difference in the coil current and in
V_sens on the output grid, the lowest V_sens of both engines, E_suppression of both and
the co-simulation's energy residual. Not a test (the test is its H = 1e-4 s row).
"""

from __future__ import annotations

import tempfile

import numpy as np

from cosim.master import cosimulate
from cosim.reference import simulate
from cosim.scenario import load_scenario
from cosim.thesis_data import DATA
from fmus.build import build_all

SEPARATION = [
    "coil.N=870",
    "coil.A_eq=0.0016",
    "coil.l=6.08e-5",
    "coil.x0=1.26e-5",
    "coil.R_c=54.5",
    "coil.m=1.6",
    "detector.method=none",
    "load.F=16.0",
    "load.t_start=0.005",
    "run.stop_time=0.06",
    "run.output_interval=2e-4",
    "circuit.activation=none",
    "circuit.Z_x=1100.0",
    "circuit.V_sup=12.0",
    "circuit.V_clamp=3.0",
]


def main() -> None:
    path = DATA / "scenarios" / "activation_capacitor.toml"
    print(
        f"{'element':8s} {'H (s)':>8s} {'max|di| (A)':>12s} {'max|dV| (V)':>12s} {'V_min cosim':>12s}"
        f" {'V_min ref':>10s} {'E_supp cosim (J)':>17s} {'E_supp ref (J)':>15s} {'residual (J)':>13s}"
    )
    with tempfile.TemporaryDirectory() as d:
        fmus = build_all(d)
        for sup in ("none", "diode", "clamp"):
            ref = None
            for H in (5e-5, 1e-4, 2e-4):
                sc = load_scenario(path, SEPARATION + [f"circuit.suppression={sup}", f"cosim.step={H}"])
                ref = ref or simulate(sc)
                co = cosimulate(sc, fmus)
                c, s = co.columns, co.summary
                di = np.max(np.abs(c["coil.i"] - ref.columns["i"]))
                dV = np.max(np.abs(c["coil.V_sens"] - ref.columns["V_sens"]))
                E_ref = ref.summary["E_suppression"]
                dE = abs(s["E_suppression"] - E_ref) / E_ref if E_ref else 0.0
                print(
                    f"{sup:8s} {H:8.0e} {di:12.2e} {dV:12.2e} {c['coil.V_sens'].min():12.6f}"
                    f" {ref.columns['V_sens'].min():10.6f} {s['E_suppression']:17.12f}"
                    f" {E_ref:15.12f} {dE:9.1e} {s['energy_residual']:13.2e}"
                )


if __name__ == "__main__":
    main()
