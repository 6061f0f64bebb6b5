"""The FEM figures (5.9-5.13, 6.3, 6.5) are written (fast variants) and show the
thesis's findings with our numbers (docs/fem.md, "Figures")."""

import json
from functools import cache

import numpy as np
import pytest

from cosim import figures
from cosim.gallery import fem as _fem

FEM_FIGS = ["5.9", "5.10", "5.11", "5.12", "5.13", "6.3", "6.5"]


@cache
def fast(num):
    return figures.get(num).compute(fast=True)


@pytest.mark.parametrize("num", FEM_FIGS)
def test_fem_figure_written(num, written_figure):
    written_figure(fast(num))


def test_reproduce_cli_writes_fig_5_13(cli, tmp_path, monkeypatch):
    # the CLI path of one FEM figure (fast: the real run is the same code on a finer mesh)
    mod = figures.get("5.13")
    monkeypatch.setattr(mod, "compute", lambda fast=False, _c=mod.compute: _c(fast=True))
    code, out, err = cli("reproduce", "5.13", "--out", tmp_path)
    assert code == 0, err
    assert (tmp_path / "fig_5_13.csv").exists() and (tmp_path / "fig_5_13.png").exists()
    notes = json.loads((tmp_path / "fig_5_13.json").read_text())
    ratios = {k: v for k, v in notes.items() if k.startswith("ratio | open_100um")}
    assert len(ratios) == 2 and all(0.7 < v < 0.96 for v in ratios.values())


@pytest.mark.parametrize("whole, lo, hi", [(True, 0.70, 0.80), (False, 0.90, 0.96)])
def test_dip_largest_for_laminated_smallest_for_solid(whole, lo, hi):
    f = _fem.findings(True, whole)
    dips = [f[a]["dip_V"] for a in ("laminated", "partial", "solid")]
    # ordering of the thesis (Fig 5.13); margins well above the coarse-mesh error
    # (the fast and full runs differ by < 0.2 % in the dip, 9.70 vs 9.71 V laminated)
    assert dips[0] > dips[1] * 1.01 and dips[1] > dips[2] * 1.03
    early = [f[a]["dip_5ms_V"] for a in ("laminated", "partial", "solid")]
    assert early[0] > early[1] > early[2]  # smaller initial gradient when solid
    # measured: whole conductor 0.749, armature only 0.933 (thesis: "almost half";
    # docs/thesis-notes.md, "Laminated against solid")
    assert lo < dips[2] / dips[0] < hi


def test_x_eddy_grows_as_lamination_is_removed():
    f = _fem.findings(True)
    # x_eddy < 0: the eddy currents hold the flux up, the coil "sees" a smaller opening
    parts = [f[a]["x_eddy_eddy_part_m"] for a in ("laminated", "partial", "solid")]
    assert parts[0] == 0.0 and parts[2] < parts[1] < -5e-6
    mags = [abs(f[a]["x_eddy_at_dip_m"]) for a in ("laminated", "partial", "solid")]
    assert mags[0] < mags[1] < mags[2]


def test_solid_flux_lags_the_ideal_flux():
    f = _fem.findings(True)
    # half-way fall of phi_eddy after that of phi_fl: the laminated lag (leakage
    # only) is the baseline; eddy currents add to it
    assert f["solid"]["flux_lag_s"] > 0
    assert f["solid"]["flux_lag_s"] > 1.5 * f["laminated"]["flux_lag_s"]
    assert f["laminated"]["flux_lag_s"] < f["partial"]["flux_lag_s"] < f["solid"]["flux_lag_s"]
    fr = _fem.separation("solid", True)
    T = fr.table
    moving = fr.time > _fem.t_load(True) + 2e-3
    assert np.all(T["phi"][moving] > T["phi_fl"][moving])


@pytest.mark.parametrize("whole", [True, False])
def test_moving_energy_balance_within_one_percent(whole):
    f = _fem.findings(True, whole)
    for a in ("laminated", "partial", "solid"):
        # of the supply's energy (measured <= 0.61 % fast); of the coil-terminal input
        # 0.6-1.1 % at the fast 0.4 ms step (the first-order power quadrature), so 1.5 %
        assert abs(f[a]["energy_mismatch_of_supply"]) < 0.01
        assert abs(f[a]["energy_rel_mismatch"]) < (0.015 if whole else 0.01)


def test_fig_6_3_eddy_currents_grow_at_the_surface():
    n = fast("6.3").notes
    J = [v for k, v in n.items() if k.endswith("J_eddy_max_A_m2")]
    s = [v for k, v in n.items() if k.endswith("BX_surface_over_mid")]
    assert J[0] == 0.0 and J[2] > J[1] > 0
    assert s[-1] > 3 * s[0]
    # the eddy currents' own field reverses B_X just inside the pole-side surface, the
    # mid-thickness (8 mm deep, diffusion time ~2.5 s) is untouched within 1 %
    BX = [v for k, v in n.items() if k.endswith("BX_surface_T")]
    mid = [v for k, v in n.items() if k.endswith("BX_mid_T")]
    assert BX[0] > 0 > BX[-1] and abs(BX[-1]) > 2 * BX[0]
    assert np.allclose(mid, mid[0], rtol=1e-2)


def test_fig_6_5_fem_below_lumped_without_eddy():
    n = fast("6.5").notes
    fem = n["FEM (solid armature): dip_V"]
    assert n["lumped, no eddy current: dip_V"] > 1.05 * fem
    # the fitted eddy cells bring the lumped curve closer to the FEM
    assert (
        n["lumped, FEM-fitted eddy cells: rms_V_sens_minus_FEM_V"]
        < 0.6 * n["lumped, no eddy current: rms_V_sens_minus_FEM_V"]
    )


@pytest.mark.slow
@pytest.mark.parametrize("whole", [True, False])
def test_fast_variant_gives_the_full_findings(whole):
    """The fast figures are the full ones on a coarser mesh and step: the findings agree
    (measured: dips within 0.2 %, flux lags within 0.6 ms, x_eddy within 9 um; the
    solid whole conductor's flux lag, 6.4 ms full, differs by 2.1 ms: its flux has not
    settled by the fast run's 30 ms, which moves the half-way level)."""
    fa, fu = _fem.findings(True, whole), _fem.findings(False, whole)
    for a in ("laminated", "partial", "solid"):
        assert fa[a]["dip_V"] == pytest.approx(fu[a]["dip_V"], rel=0.01)
        lag_tol = 2.5e-3 if (whole and a == "solid") else 1e-3
        assert fa[a]["flux_lag_s"] == pytest.approx(fu[a]["flux_lag_s"], abs=lag_tol)
        assert fa[a]["x_eddy_at_dip_m"] == pytest.approx(fu[a]["x_eddy_at_dip_m"], abs=2e-5)
    r = [f["solid"]["dip_V"] / f["laminated"]["dip_V"] for f in (fa, fu)]
    assert r[0] == pytest.approx(r[1], abs=0.01)
    assert abs(fu["solid"]["energy_rel_mismatch"]) < 1e-3  # full: 3.2e-4 / 1.1e-4
