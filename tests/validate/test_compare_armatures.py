"""`selfsense compare laminated solid`: the two armatures, FEM and the calibrated coil."""

import math

import numpy as np
import pytest

from cosim.cli import main
from cosim.compare_armatures import armature_rows, holding_current
from cosim.results import read_results
from cosim.validate import ROOT


def test_holding_current_agrees_with_the_independent_static_solves():
    # oracle: data/fem/static_default.csv (`selfsense fem static`, its own solves) at
    # contact: linear materials, so f_m ~ i^2 and i_hold = i_k sqrt(F / f_k). The table's
    # force is -dW'/dx of a spline (0.47 % max off the eggshell force, docs/fem.md), so
    # the current agrees to half that: 0.3 %.
    st = read_results(ROOT / "data" / "fem" / "static_default.csv")
    k = np.nonzero((st["x"] == 0.0) & (st["i"] > 0))[0][0]
    for F in (16.0, 60.0, 1400.0):
        want = st["i"][k] * math.sqrt(F / st["f_m"][k])
        assert holding_current(F) == pytest.approx(want, rel=3e-3)
    # the B-H table holds the same load with less current (higher initial permeability)
    bh = ROOT / "data" / "fem" / "tables_bh.csv"
    assert holding_current(16.0, bh) < holding_current(16.0)
    assert math.isnan(holding_current(1e7))  # beyond the table's currents


@pytest.mark.slow
def test_compare_laminated_solid_side_by_side(capsys, monkeypatch):
    # measured: FEM and calibrated coil agree on the held verdict everywhere, the dip to
    # 1 % (3.6 % on the recovery at 8 ms, solid: a 0.55 V dip), the threshold alarm to
    # 0.06 ms (bounds x 1.5), the GLR alarm to one 0.1 ms sample; the solid dip is below the laminated
    # one on every profile (the eddy currents slow the flux change)
    # the command's own rows (one pass over the profiles: the coupled runs take ~40 s)
    import cosim.compare_armatures as ca

    rows: list = []
    monkeypatch.setattr(ca, "armature_rows", lambda *a: rows.extend(armature_rows(*a)) or rows)
    assert main(["compare", "laminated", "solid"]) == 0
    assert "Smallest stand-by current" in capsys.readouterr().out
    by = {(r["profile"], r["armature"], r["engine"].split()[0]): r for r in rows}
    for (p, a, e), r in by.items():
        if e != "FEM":
            continue
        lum = by[p, a, "lumped"]
        assert lum["held"] == r["held"], (p, a)
        assert lum["dip_V"] == pytest.approx(r["dip_V"], rel=0.055), (p, a)
        assert abs(lum["t_threshold_ms"] - r["t_threshold_ms"]) < 0.09, (p, a)
        assert abs(lum["t_glr_ms"] - r["t_glr_ms"]) <= 0.1 + 1e-9, (p, a)
        if a == "solid":
            assert r["dip_V"] < by[p, "laminated", "FEM"]["dip_V"]
