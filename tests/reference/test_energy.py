"""Energy balance of the reference: supply = ohmic + eddy + change of magnetic energy +
mechanical work (+ capacitor, supplementary-inductor and spark terms)."""

import pytest

from cosim.reference import simulate
from cosim.thesis_data import scenario

COIL = {"N": 500.0, "A_eq": 0.001, "l": 1e-4, "R_c": 100.0, "m": 0.2}  # Table 5.4
DET = {"method": "glr", "h": 50.0, "M": 20, "noise_sigma": 0.005}


@pytest.mark.parametrize("activation", ["direct", "capacitor", "inductor"])
def test_energy_balance_with_motion_and_activation(activation):
    sc = scenario(
        "test",
        run={"stop_time": 0.12, "output_interval": 1e-4, "seed": 3},
        coil=COIL,
        circuit={"V_sup": 12.0, "Z_x": 500.0, "V_up": 40.0, "activation": activation, "i_safe": 0.3},
        detector=DET,
        load={"kind": "step", "F": 15.0, "t_start": 0.06},
    )
    res = simulate(sc)
    s = res.summary
    assert s["t_detect"] is not None and s["W_mech"] != 0.0  # it moved and it activated
    # 1e-4 of the supply energy is our bound; the integrator's rtol is 1e-10
    assert abs(s["energy_residual"]) < 1e-4 * s["E_supply"]


def test_energy_balance_with_eddy_cells(tmp_path):
    cal = tmp_path / "cal.toml"
    cal.write_text("[eddy]\nR_e = [3e5, 1e6]\nG_e = [300.0, 100.0]\n")
    sc = scenario(
        "test",
        run={"stop_time": 0.1, "output_interval": 1e-4},
        coil=dict(COIL, eddy="calibration", calibration=str(cal)),
        circuit={
            "V_sup": 12.0,
            "Z_x": 500.0,
            "V_up": 40.0,
            "activation": "direct",
            "i_safe": 0.3,
            "t_trigger": 0.055,
        },
        load={"kind": "step", "F": 15.0, "t_start": 0.05},
    )
    s = simulate(sc).summary
    assert s["E_eddy"] > 0
    assert abs(s["energy_residual"]) < 1e-4 * s["E_supply"]
