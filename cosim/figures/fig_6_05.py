"""Fig 6.5: FEM against the lumped model (thesis: FEM, experiment, and the lumped model
"with i = 0, i.e. no eddy current"). No experiment here; we compare the FEM separation
of Table 5.2 (solid armature, 16 N, 100 um opening, ``cosim/gallery/fem.py``) with

* the lumped reference without eddy cells (``cosim.lumped.reference``; gap ``x0 + x`` with
  ``x0`` = 12.6 um residual + 100 um opening, so both start at the same gap), and
* the lumped reference with the Foster eddy cells fitted to a held-armature FEM
  transient at contact and a moving run, on the coil's flux
  (``data/calibration/fem_solid_coilflux.toml``: the analytic law has no armature flux of
  its own for the armature-flux cells of ``fem_solid.toml``), an extra check of the
  calibration away from the gap it was fitted at.

Notes: largest drop of ``V_sens`` and opening at 20 ms of each, and the RMS difference
of ``V_sens`` to the FEM over the run.
"""

from pathlib import Path

import numpy as np

from ..gallery import fem as _fem
from ..gallery.figure import Curve, FigureData, Panel
from ..reference import simulate
from ..thesis_data import scenario

FIGURE = "6.5"
TITLE = "FEM against the lumped model without eddy currents (solid armature)"
CALIBRATION = Path(__file__).resolve().parents[2] / "data" / "calibration" / "fem_solid_coilflux.toml"


def lumped(fast: bool, eddy: bool):
    """Reference run of the separation case (lumped coil, Table 5.2)."""
    c = _fem.case("solid", fast)
    coil = {k: c["coil"][k] for k in ("N", "A_eq", "l", "R_c", "m")}
    coil["x0"] = c["coil"]["x0"] + c["geometry"]["x"]
    if eddy:
        coil.update(eddy="calibration", calibration=str(CALIBRATION))
    return simulate(
        scenario(
            f"Fig {FIGURE}",
            coil=coil,
            run={"stop_time": c["run"]["stop_time"], "output_interval": c["run"]["output_interval"]},
            circuit={"V_sup": c["circuit"]["V_sup"], "Z_x": c["circuit"]["Z_x"], "activation": "none"},
            load={k: c["load"][k] for k in ("kind", "F", "t_start")},
        )
    )


def compute(fast: bool = False) -> FigureData:
    fr = _fem.separation("solid", fast)
    t = fr.time
    curves = [Curve("FEM (solid armature)", t, {"x": fr.table["x"], "V_sens": fr.table["V_sens"]})]
    notes = {}
    V_fem = fr.table["V_sens"]
    for label, eddy in (("lumped, no eddy current", False), ("lumped, FEM-fitted eddy cells", True)):
        res = lumped(fast, eddy)
        x = np.interp(t, res.time, res.columns["x"])
        V = np.interp(t, res.time, res.columns["V_sens"])
        curves.append(Curve(label, t, {"x": x, "V_sens": V}))
    for c in curves:
        V = c.y["V_sens"]
        notes[f"{c.series}: dip_V"] = float(V[0] - V.min())
        notes[f"{c.series}: t_dip_s"] = float(t[int(np.argmin(V))])
        notes[f"{c.series}: x_at_20ms_m"] = float(np.interp(0.02, t, c.y["x"]))
        notes[f"{c.series}: rms_V_sens_minus_FEM_V"] = float(np.sqrt(np.mean((V - V_fem) ** 2)))
    return FigureData(
        FIGURE,
        TITLE,
        "time",
        "time (ms)",
        curves,
        [Panel("x", "x (mm)", scale=1e3, xscale=1e3), Panel("V_sens", "V_sens (V)", xscale=1e3)],
        notes,
    )
