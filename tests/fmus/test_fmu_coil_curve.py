"""The coil FMU's eddy-displacement curve (eddy_curve_file, thesis 5.44) against the
reference's (coil.eddy = "curve"), driven through raw FMI calls (FMPy's low-level API,
tests/fmus/fmu_master.py)."""

from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmu_master import Slave, run

from cosim.reference import coil_from_scenario, simulate
from cosim.thesis_data import scenario

ROOT = Path(__file__).resolve().parents[2]
TABLE = ROOT / "data/fem/tables_linear.csv"
H = 1e-4


def rel(a, b):
    """Max-norm error relative to the signal's size."""
    return float(np.max(np.abs(np.asarray(a) - b)) / np.max(np.abs(b)))


def _curve(path):
    # a switch-on-like eddy-displacement: 40 um decaying with 2 ms, samples every 0.7 ms
    # (off the communication grid), then a 10 us bump, held after 15.4 ms
    t = np.arange(0.0, 16e-3, 7e-4)
    x = 4e-5 * np.exp(-t / 2e-3) + 1e-5 * np.exp(-(((t - 10e-3) / 2e-3) ** 2)) - 1e-6
    path.write_text("time,x_eddy\n" + "".join(f"{a:.17g},{b:.17g}\n" for a, b in zip(t, x)))
    return path


@pytest.mark.parametrize("law, stop", [("analytic", 0.02), ("table", 0.012)])
def test_coil_fmu_curve_matches_the_reference(fmu_paths, tmp_path, law, stop):
    # a stand-by start at 12 V through 500 ohm with the curve's x_eddy(0) in the circuit,
    # the armature pulled off by 300 N at 8 ms (on the grid) while x_eddy(t) changes
    # (the table law's run shorter: its reference is 3 times slower).
    # Constant drive (no coupling error); both engines integrate tightly (reference rtol
    # 1e-10, FMU 1e-12): what differs is the two integrators and rounding, so 1e-6
    # relative is the required bound, as for the table law.
    curve = _curve(tmp_path / "x_eddy.csv")
    coil = {"x0": 12.6e-6, "eddy": "curve", "eddy_curve": str(curve)}
    if law == "table":
        coil.update(model="table", table=str(TABLE))
    sc = scenario(
        "t",
        run={"stop_time": stop, "output_interval": H},
        coil=coil,
        circuit={"V_sup": 12.0, "Z_x": 500.0, "activation": "none"},
        detector={"method": "none"},
        load={"kind": "step", "F": 300.0, "t_start": 0.008},
    )
    ref = simulate(sc)
    c = coil_from_scenario(sc["coil"])
    params = {
        "N": c.N,
        "A_eq": c.A_eq,
        "l": c.l,
        "x0": c.x0,
        "R_c": c.R_c,
        "m": c.m,
        "eddy_curve_file": str(curve),
        "rtol": 1e-12,
        "initial": 0,
    }
    if law == "table":
        params.update(table_file=str(TABLE), table_x_ref=c.law.x_ref)
    outs = ["i", "V_sens", "x", "psi", "f_m", "W_mag", "x_eddy", "E_eddy"]
    tf, r = run(
        fmu_paths["coil"],
        stop,
        H,
        outs,
        params=params,
        inputs={"V_th": 12.0, "R_th": 500.0, "F_ex": lambda t: 300.0 if t >= 0.008 - 1e-12 else 0.0},
    )
    col = ref.columns
    assert np.allclose(tf, ref.time, rtol=0, atol=1e-12)
    assert col["x"].max() > 1e-4  # the armature flies off
    assert rel(col["x_eddy"], [c.curve.value(t) for t in ref.time]) < 1e-12  # the curve itself
    for k in ("i", "V_sens", "x", "psi", "f_m", "W_mag", "x_eddy"):
        assert rel(r[k], col[k]) < 1e-6, (k, rel(r[k], col[k]))
    # the books: the curve's work is in E_eddy, the same in both engines, and the
    # reference's close (E_supply - E_ohm - E_eddy - dW_mag - W_mech)
    assert abs(r["E_eddy"][-1] - ref.summary["E_eddy"]) < 1e-6 * abs(ref.summary["E_eddy"])
    assert abs(ref.summary["E_eddy"]) > 1e-3 * ref.summary["E_supply"]  # the term matters
    assert abs(ref.summary["energy_residual"]) < 1e-8 * ref.summary["E_supply"]


def test_coil_fmu_refuses_a_bad_curve(fmu_paths, tmp_path):
    for text in (
        "time,x\n0,0\n1,0\n",
        "time,x_eddy\n0,0\n0,1\n",
        "time,x_eddy\n0,0\n",
        "time,x_eddy\n0,a\n1,0\n",
    ):
        bad = tmp_path / "bad.csv"
        bad.write_text(text)
        with pytest.raises(FMICallException):
            Slave(fmu_paths["coil"], params={"eddy_curve_file": str(bad)})


def test_coil_fmu_constant_curve_is_a_larger_residual_gap_through_the_inductor_join(fmu_paths, tmp_path):
    # the analytic law's exact oracle in the FMU alone: a constant x_eddy is x0 + x_eddy,
    # here through the supplementary inductor's join at 5 ms (L_th 0 -> 2 H, i_join
    # 0.5 A, flux rule) and its di/dt path afterwards, the armature pulled off at 3 ms.
    # Only rounding differs (1e-9 relative: measured 1e-15)
    xe = 2e-5
    curve = tmp_path / "c.csv"
    curve.write_text(f"time,x_eddy\n0,{xe!r}\n1,{xe!r}\n")
    inputs = {
        "V_th": 12.0,
        "R_th": 500.0,
        "L_th": lambda t: 2.0 if t >= 0.005 - 1e-12 else 0.0,
        "i_join": 0.5,
        "F_ex": lambda t: 300.0 if t >= 0.003 - 1e-12 else 0.0,
    }
    outs = ["i", "V_sens", "x", "psi", "W_mag", "E_join", "E_eddy"]
    common = {"initial": 0, "rtol": 1e-10}
    _, a = run(fmu_paths["coil"], 0.015, H, outs, params=dict(common, x0=1e-5 + xe), inputs=inputs)
    _, b = run(
        fmu_paths["coil"],
        0.015,
        H,
        outs,
        params=dict(common, x0=1e-5, eddy_curve_file=str(curve)),
        inputs=inputs,
    )
    assert a["E_join"][-1] > 0 and a["x"].max() > 1e-4  # it joined and it moved
    for k in ("i", "V_sens", "x", "psi", "W_mag", "E_join"):
        assert rel(b[k], a[k]) < 1e-9, (k, rel(b[k], a[k]))
    assert abs(b["E_eddy"][-1]) < 1e-15  # a constant curve does no work
