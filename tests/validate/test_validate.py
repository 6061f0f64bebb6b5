"""`selfsense validate`: the FEM against the lumped coils on the held-out separations."""

import math

import numpy as np
import pytest

import cosim.validate as val
from cosim.cli import main


def test_laminated_table_coil_meets_the_bounds_and_the_analytic_coil_does_not():
    # held-out: the laminated FEM separation (linear materials, sigma = 0); the table coil
    # needs no cells. Measured: table V_rms 0.01 % (replay) / 0.08 % (coupled) of the
    # 9.71 V dip; analytic 6.3 % / 3.2 %, dip +10 % / +5.9 %.
    rows = {(r.coil, r.mode): r for r in val.validate_variant("laminated", ("analytic", "table"))}
    for mode in ("replay", "coupled"):
        tab, ana = rows["table", mode], rows["analytic", mode]
        assert tab.calibrated and tab.passed(), tab.metrics
        assert not ana.calibrated and not ana.passed()
        assert tab.metrics["V_rms_over_dip"] < 0.1 * ana.metrics["V_rms_over_dip"]
    assert math.isnan(rows["table", "replay"].metrics["x_over_xmax"])  # x imposed
    assert rows["table", "coupled"].metrics["held_same"]


def test_cli_writes_the_table_and_exits_1_on_a_missed_bound(tmp_path, monkeypatch, capsys):
    # the 60 N step (25 ms, the shortest stored profile), laminated: the table coil passes
    out = tmp_path / "v"
    args = [
        "validate",
        "laminated",
        "--coils",
        "table",
        "--profiles",
        "step_60N",
        "--out",
        str(out),
        "--no-plot",
    ]
    # with the baselines (5.44 with the FEM's own x_eddy(t)) listed beside the calibrated
    # coil: analytic+curve misses the bounds coupled (the analytic force, measured 4.2 %
    # of the dip) and the exit code stays 0
    assert main([*args[:4], "analytic+curve", "table+curve", *args[4:]]) == 0
    md = (out / "validate.md").read_text()
    assert "| step_60N | laminated | table | coupled | yes | yes |" in md
    assert "| step_60N | laminated | analytic+curve | coupled | no | no |" in md
    assert "## Baselines" in md and "| step_60N | laminated | table+curve | replay |" in md
    lines = (out / "validate.csv").read_text().splitlines()
    head = lines[0].split(",")
    assert lines[0].startswith("profile,variant,coil,mode,calibrated,passed") and len(lines) == 1 + 6
    rows = [dict(zip(head, ln.split(","))) for ln in lines[1:]]
    base = {(r["coil"], r["mode"]): float(r["V_rms_over_dip"]) for r in rows if r["calibrated"] == "no"}
    # replay: 5.44 with the FEM's x_eddy inverts its extraction 5.43, so V_sens is the
    # FEM's up to the FEM's time step and the curve's linear interpolation (measured
    # 0.04-0.05 % of the dip): an oracle of the curve coil and of the extraction together
    assert base["analytic+curve", "replay"] < 1e-3 and base["table+curve", "replay"] < 1e-3
    assert base["analytic+curve", "coupled"] > 0.02  # the analytic force (measured 4.2 %)
    assert "base" in capsys.readouterr().out
    monkeypatch.setitem(val.BOUNDS, "V_rms_over_dip", 1e-6)
    assert main(args) == 1
    assert "FAIL" in capsys.readouterr().out
    assert main(["validate", "bogus", "--out", str(out)]) == 2
    assert main(["validate", "solid", "--coils", "magic", "--out", str(out)]) == 2


def test_the_table_curve_is_what_the_table_does_not_hold():
    # a FEM flux linkage equal to the table's at the FEM's (x, i) leaves nothing to replay;
    # one whose reluctance is larger by d x_eddy = 3 um leaves exactly that (both by
    # R = N^2 i / psi = (l + x0 + x + x_eddy)/(mu0 A_eq), the series reading of 5.43)
    from cosim.lumped.coil_table import load_table_law
    from cosim.lumped.constants import MU0

    law = load_table_law(val.TABLE)
    coil = {"N": 870.0, "A_eq": 0.0016}
    x, i = np.array([0.0, 1e-4, 2e-3]), np.array([0.02, 0.05, 0.3])
    psi = np.array([law.psi(a, b) for a, b in zip(x, i)])
    assert np.all(val.table_curve({"i": i, "psi": psi, "x": x}, coil, law) == 0.0)
    k = MU0 * coil["A_eq"] * coil["N"] ** 2
    psi2 = k * i / (k * i / psi + 3e-6)
    got = val.table_curve({"i": i, "psi": psi2, "x": x}, coil, law)
    assert np.allclose(got, 3e-6, rtol=1e-12, atol=0)


@pytest.mark.slow
def test_solid_calibrated_table_coil_meets_the_bounds(tmp_path):
    # measured (replay / coupled): V_rms 0.25 % / 0.21 % of the 9.06 V dip, dip 0.13 % /
    # 0.02 %, x_eddy 0.26 % / 0.25 % of its peak (cells on the armature flux; the analytic
    # coil takes no such cells, so "analytic+cells" gives no row)
    rows = val.validate_variant("solid", ("analytic+cells", "table+cells"))
    for r in rows:
        assert r.passed() == (r.coil == "table+cells"), (r.coil, r.mode, r.metrics)
        if r.coil == "table+cells":  # 1.5 x measured
            assert r.metrics["V_rms_over_dip"] < 0.0045 and r.metrics["x_eddy_over_peak"] < 0.014
    coils = ["--coils", "analytic", "analytic+cells", "table", "table+cells"]  # not the baselines
    assert main(["validate", "solid", "--profiles", "separation", *coils, "--out", str(tmp_path)]) == 0
    assert (tmp_path / "overlay_separation_solid.png").stat().st_size > 0
