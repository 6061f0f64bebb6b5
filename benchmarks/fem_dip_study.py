"""Why the solid armature lowers the largest V_sens drop by only 7 % (thesis: about half).

Run: ``PYTHONPATH=. python benchmarks/fem_dip_study.py``. Not a timing benchmark: it
prints the measured ratio ``dip(solid) / dip(laminated)`` of the largest drop of
``V_sens`` (and of the drop 5 ms after the load) for variations of the Figs 5.9-5.13
separation case (``data/fem/cases/separation.toml``, default mesh), one factor at a
time: the load (speed of the separation against the armature's eddy time), the start
(from contact at a lower stand-by current), the armature thickness and the armature
permeability. Each run stops when the armature is about 10 mm open.
"""

from __future__ import annotations

import math
import time

import numpy as np

from cosim.fem_case import simulate
from cosim.gallery import fem as _fem

STEP = 2e-4


def stop_for(F: float, t0: float = 0.005, m: float = 1.6, x_end: float = 0.01) -> float:
    """Time (s) at which a free mass under ``F`` would be ``x_end`` open, plus 20 %."""
    t = t0 + 1.2 * math.sqrt(2 * x_end * m / F)
    return round(t / STEP) * STEP


def ratio(label: str, extra: tuple, F: float) -> dict:
    extra = extra + (f"load.F={F}", f"run.stop_time={stop_for(F)}")
    out = {}
    for arm in ("laminated", "solid"):
        fr = simulate(_fem.case(arm, False, extra))
        V = fr.table["V_sens"]
        tl = _fem.case(arm, False, extra)["load"]["t_start"]
        k5 = int(np.argmin(abs(fr.time - (tl + 5e-3))))
        out[arm] = (V[0] - V.min(), V[0] - V[k5], fr.res.energy_balance()["rel_mismatch"])
    r = out["solid"][0] / out["laminated"][0]
    r5 = out["solid"][1] / out["laminated"][1]
    print(f"| {label} | {out['laminated'][0]:.2f} | {out['solid'][0]:.2f} | {r:.3f} | {r5:.3f} |", flush=True)
    return {"ratio": r, "ratio_5ms": r5}


def main():
    t0 = time.perf_counter()
    print(
        "| variation | largest drop laminated (V) | solid (V) | solid/laminated | same, 5 ms after the load |"
    )
    print("|---|---|---|---|---|")
    ratio("case as curated (16 N, 100 um open, 21.6 mA)", (), 16.0)
    for F in (32.0, 64.0, 128.0):
        ratio(f"load {F:g} N", (), F)
    # from contact (x0 = 12.6 um): 16 N needs i_sb <= 10.7 mA; Z_x = 1500 ohm gives 7.8 mA
    for Z in (1100.0, 1500.0, 3000.0, 10000.0):
        i = 12.0 / (Z + 54.5) * 1e3
        ratio(
            f"from contact, Z_x = {Z:g} ohm ({i:.1f} mA), 16 N",
            ("geometry.x=0.0", f"circuit.Z_x={Z}", "solver.hold_until=0.005"),
            16.0,
        )
    ratio("from 30 um open, 21.6 mA, 40 N", ("geometry.x=3e-5",), 40.0)
    ratio("from contact, 21.6 mA, 100 N", ("geometry.x=0.0",), 100.0)
    for t in (0.008, 0.004):
        ratio(
            f"armature {t * 1e3:g} mm thick (mass kept 1.6 kg)", (f"geometry.armature_thickness={t}",), 16.0
        )
    ratio("armature mu_r = 200", ("materials.armature_mu_r=200.0",), 16.0)
    print(f"({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
