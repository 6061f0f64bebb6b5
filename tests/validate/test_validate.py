"""`selfsense validate`: the FEM against the lumped coils on the held-out separations."""

import math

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
    out = tmp_path / "v"
    args = [
        "validate",
        "laminated",
        "--coils",
        "table",
        "--profiles",
        "separation",
        "--out",
        str(out),
        "--no-plot",
    ]
    assert main(args) == 0
    md = (out / "validate.md").read_text()
    assert "| separation | laminated | table | coupled | yes | yes |" in md
    head = (out / "validate.csv").read_text().splitlines()
    assert head[0].startswith("profile,variant,coil,mode,calibrated,passed") and len(head) == 1 + 2
    monkeypatch.setitem(val.BOUNDS, "V_rms_over_dip", 1e-6)
    assert main(args) == 1
    assert "FAIL" in capsys.readouterr().out
    assert main(["validate", "bogus", "--out", str(out)]) == 2
    assert main(["validate", "solid", "--coils", "magic", "--out", str(out)]) == 2


@pytest.mark.slow
def test_solid_calibrated_table_coil_meets_the_bounds(tmp_path):
    # measured (replay / coupled): V_rms 0.30 % / 0.29 % of the 9.06 V dip, dip 0.17 % /
    # 0.09 %, x_eddy 0.3 % / 0.9 % of its peak; the analytic coil with the same cells:
    # 7.0 % / 3.7 %
    rows = val.validate_variant("solid", ("analytic+cells", "table+cells"))
    for r in rows:
        assert r.passed() == (r.coil == "table+cells"), (r.coil, r.mode, r.metrics)
        if r.coil == "table+cells":  # 1.5 x measured
            assert r.metrics["V_rms_over_dip"] < 0.0045 and r.metrics["x_eddy_over_peak"] < 0.014
    assert main(["validate", "solid", "--profiles", "separation", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "overlay_separation_solid.png").stat().st_size > 0
