"""The coil FMU's table law (table_file) against the reference's (cosim.lumped.coil_table),
driven through raw FMI calls (FMPy's low-level API, tests/fmus/fmu_master.py)."""

from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmu_master import Slave, run

from cosim.reference import coil_from_scenario, simulate
from cosim.thesis_data import scenario

ROOT = Path(__file__).resolve().parents[2]
BH = ROOT / "data/fem/tables_bh.csv"
#: cells on the coil's flux (cell_flux = coil, the table law of this file); the armature-flux
#: law against the reference: tests/fmus/test_fmu_coil_armature.py
CELLS = ROOT / "data/calibration/fem_solid_coilflux.toml"
H = 1e-4


def rel(a, b):
    """Max-norm error relative to the signal's size."""
    return float(np.max(np.abs(np.asarray(a) - b)) / np.max(np.abs(b)))


def _params(coil, law_path, x_ref, rtol=1e-12):
    p = {
        "N": coil.N,
        "A_eq": coil.A_eq,
        "l": coil.l,
        "x0": coil.x0,
        "R_c": coil.R_c,
        "m": coil.m,
        "n_e": coil.n_eddy,
        "table_file": str(law_path),
        "table_x_ref": x_ref,
        "rtol": rtol,
    }
    for k in range(coil.n_eddy):
        p[f"R_e[{k + 1}]"], p[f"G_e[{k + 1}]"] = float(coil.eddy.R_e[k]), float(coil.eddy.G_e[k])
    return p


@pytest.mark.parametrize("V, F", [(12.0, 300.0), (95.0, 0.0)])
def test_coil_fmu_table_law_matches_the_reference(fmu_paths, V, F):
    # constant drive (no coupling error): a switch-on from zero current (12 V through
    # 500 ohm, the armature pulled off by 300 N at 10 ms, on the grid), and a 95 V
    # activation into saturation. Both engines integrate tightly (reference rtol 1e-10,
    # FMU 1e-12): the only differences are the two integrators and rounding, so 1e-6
    # relative is the required bound.
    Z = 500.0 if V == 12.0 else 0.0
    sc = scenario(
        "t",
        run={"stop_time": 0.03, "output_interval": H, "initial": "zero"},
        coil={
            "x0": 12.6e-6,
            "eddy": "calibration",
            "calibration": str(CELLS),
            "model": "table",
            "table": str(BH),
        },
        circuit={"V_sup": V, "Z_x": Z, "activation": "none"},
        detector={"method": "none"},
        load={"kind": "step", "F": F, "t_start": 0.01},
    )
    ref = simulate(sc)
    coil = coil_from_scenario(sc["coil"])
    col = ref.columns
    tf, r = run(
        fmu_paths["coil"],
        0.03,
        H,
        ["i", "V_sens", "x", "psi", "f_m", "W_mag", "x_eddy"],
        params=dict(_params(coil, BH, coil.law.x_ref), initial=1),
        inputs={"V_th": V, "R_th": Z, "F_ex": lambda t: F if t >= 0.01 - 1e-12 else 0.0},
    )
    assert np.allclose(tf, ref.time, rtol=0, atol=1e-12)
    if F:
        assert col["x"].max() > 1e-3  # the armature flies off
    for k in ("i", "V_sens", "x", "psi", "f_m", "W_mag"):
        if np.max(np.abs(col[k])) > 1e-12:  # x stays 0 (to 1e-30) when held
            assert rel(r[k], col[k]) < 1e-6, (k, rel(r[k], col[k]))


def test_coil_fmu_table_law_at_points(fmu_paths):
    # the stand-by initial state of the FMU is psi(x, i_sb) of the table law, and its
    # outputs at t = 0 are the law's: the C and Python interpolants agree to rounding
    from cosim.lumped.coil_table import load_table_law

    law = load_table_law(BH)
    for x, i_sb in ((0.0, 0.0216), (3e-4, 0.5), (7e-3, 1.7), (2e-2, 2.5)):
        s = Slave(
            fmu_paths["coil"],
            params={"table_file": str(BH), "table_x_ref": law.x_ref, "x_start": x, "initial": 0},
            inputs={"V_th": i_sb * (54.5 + 100.0), "R_th": 100.0, "F_ex": 1e6},
        )
        psi, f_m, i, W = s.get("psi", "f_m", "i", "W_mag")
        s.free()
        assert i == pytest.approx(i_sb, rel=1e-13)
        assert psi == pytest.approx(law.psi(x, i_sb), rel=1e-13)
        assert f_m == pytest.approx(law.force(x, i_sb), rel=1e-11)
        assert W == pytest.approx(law.energy(x, psi), rel=1e-11)


def test_coil_fmu_refuses_a_bad_table(fmu_paths, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("x,i,psi\n0,0,0\n0,1,1\n1e-3,0,0\n")
    with pytest.raises(FMICallException):
        Slave(fmu_paths["coil"], params={"table_file": str(bad)})
