"""Kinematic replay (cosim.lumped.replay): the coil's fluxes along an imposed x(t)."""

from pathlib import Path

import numpy as np
import pytest

from cosim.lumped.replay import replay
from cosim.reference import coil_from_scenario, simulate
from cosim.thesis_data import scenario

ROOT = Path(__file__).resolve().parents[2]
CELLS = str(ROOT / "data/calibration/fem_solid.toml")  # cells on the armature flux (table law)
#: cells on the coil flux for the analytic law (it has no psi_a)
CELLS_COIL = str(ROOT / "data/calibration/fem_solid_coilflux.toml")


@pytest.mark.parametrize("model", ["analytic", "table"])
def test_replay_of_the_references_own_motion_gives_its_electrics(model):
    # oracle: the monolithic reference (coupled mechanics). Its x(t), sampled every 0.1 ms
    # and replayed (linear between samples), must give back its i and V_sens; bound 1e-3
    # of their range (the linear interpolation of x over 0.1 ms, measured 1e-5 .. 1e-4)
    cells = CELLS if model == "table" else CELLS_COIL
    coil = {"x0": 1.26e-5, "eddy": "calibration", "calibration": cells, "model": model}
    if model == "table":
        coil["table"] = str(ROOT / "data/fem/tables_linear.csv")
    sc = scenario(
        "t",
        run={"stop_time": 0.03, "output_interval": 1e-4},
        coil=coil,
        circuit={"V_sup": 12.0, "Z_x": 500.0, "activation": "none"},
        detector={"method": "none"},
        load={"kind": "step", "F": 80.0, "t_start": 0.005},
    )
    ref = simulate(sc)
    c = ref.columns
    assert c["x"].max() > 1e-3
    out = replay(coil_from_scenario(sc["coil"]), ref.time, c["x"], 12.0, 500.0)
    for k in ("i", "V_sens", "psi"):
        assert np.max(np.abs(out[k] - c[k])) < 1e-3 * np.ptp(c[k]), k
    assert np.max(np.abs(out["x_eddy"] - c["x_eddy"])) < 1e-3 * np.max(np.abs(c["x_eddy"]))
