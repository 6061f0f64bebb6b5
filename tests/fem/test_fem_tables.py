"""Static tables psi(x, i), W'(x, i), f_m(x, i)."""

from pathlib import Path

import numpy as np
import pytest

from cosim.cli import main
from fem.build import MaterialSpec, armature_material, core_material
from fem.geometry import EcoreGeometry
from fem.materials import MU0, LinearMaterial
from fem.mesh import MeshSpec
from fem.tables import (
    coenergy_force,
    coenergy_integral,
    graded_currents,
    graded_openings,
    read_tables,
    static_tables,
    write_tables,
)

ROOT = Path(__file__).resolve().parents[2]
N = 870
COARSE = MeshSpec(h_core=2e-3, h_air=1.6e-2, h_skin=1.5e-4)
BH = MaterialSpec(core_model="bh", armature_model="bh")


def test_graded_grids_span_contact_to_10mm_and_zero_to_v_up_over_r_c():
    x = graded_openings(1e-2)
    assert x[0] == 0 and x[-1] == 1e-2 and np.all(np.diff(x) > 0)
    assert np.all(np.diff(np.log(x[1:])) < np.log(2.05))  # graded: at most x2 per step
    i = graded_currents(1.05 * 95 / 54.5)
    assert i[0] == 0 and i[-1] >= 95 / 54.5 and np.all(np.diff(i) > 0)


def test_bh_table_at_small_current_is_the_initial_permeability_limit():
    # B -> 0: the B-H materials act like linear ones with mu_r = 1 / (mu0 nu(0)); the
    # nonlinear solve at 1e-5 A (|B| < 1e-3 T) must give that L(x) to 1e-3 (measured:
    # 2e-4 at contact, where |B| is largest)
    core, arm = core_material(BH), armature_material(BH)
    lin = [LinearMaterial(m.name, float(1 / (MU0 * m.nu(0.0)))) for m in (core, arm)]
    x = [0.0, 1e-3]
    tb = static_tables(EcoreGeometry(), N, core, arm, x, [0.0, 1e-6, 1e-5], COARSE)
    tl = static_tables(EcoreGeometry(), N, *lin, x, [0.0, 1e-6], COARSE)
    L_lin = tl.psi[:, 1] / 1e-6
    assert tb.psi[:, 1:] / tb.i[1:] == pytest.approx(np.outer(L_lin, [1, 1]), rel=1e-3)
    assert tb.newton_iterations[:, 1:].min() >= 1 and tl.newton_iterations.max() == 0


def test_linear_table_matches_the_shipped_linear_statics():
    # the project's linear statics (data/fem/static_default.csv, `selfsense fem static`
    # on the default case) at the stand-by current: same L(x) to 1e-3
    ref = np.genfromtxt(ROOT / "data/fem/static_default.csv", delimiter=",", names=True)
    sel = ref[ref["i"] == 0.0216]
    x = np.array([0.0, 1e-5, 1e-4, 1e-3])
    ms = MaterialSpec()
    tab = static_tables(
        EcoreGeometry(), N, core_material(ms), armature_material(ms), x, [0.0, 0.0216, 0.22], MeshSpec()
    )
    L_ref = np.interp(x, sel["x"], sel["L"])
    assert tab.psi[:, 1] / 0.0216 == pytest.approx(L_ref, rel=1e-3)
    # linear materials: psi proportional to i, W' = psi i / 2
    assert tab.psi[:, 2] / 0.22 == pytest.approx(tab.psi[:, 1] / 0.0216, rel=1e-9)
    assert tab.W_co[:, 2] == pytest.approx(0.5 * tab.psi[:, 2] * 0.22, rel=1e-9)


def test_coenergy_force_agrees_with_the_eggshell_force_saturated():
    # f_m = -dW'/dx at fixed i from the FEM co-energy at neighbouring openings, against the
    # Maxwell-stress force of each solve, on the shipped grid of openings, at currents from
    # the linear regime (20 mA) to deep saturation at contact (1.8 A). Bound 3 %: the
    # eggshell and virtual work agree to ~1 % on this coarse mesh (test_fem_statics),
    # plus the spline's truncation.
    core, arm = core_material(BH), armature_material(BH)
    x = graded_openings(1e-4)  # the shipped grid's first 8 openings
    tab = static_tables(EcoreGeometry(), N, core, arm, x, [0.0, 0.02, 0.2, 1.8], COARSE)
    F = coenergy_force(tab)
    assert F[1:-1, 1:] == pytest.approx(tab.f_m[1:-1, 1:], rel=0.03)
    assert np.all(np.diff(tab.psi, axis=1) > 0) and np.all(np.diff(tab.psi[:, 1:], axis=0) < 0)


def test_write_read_round_trip(tmp_path):
    core, arm = core_material(BH), armature_material(BH)
    tab = static_tables(EcoreGeometry(), N, core, arm, [0.0, 1e-4], [0.0, 0.05, 0.5], COARSE)
    write_tables(tab, tmp_path / "t.csv", {"case": "x.toml"})
    back = read_tables(tmp_path / "t.csv")
    assert np.array_equal(back.x, tab.x) and np.array_equal(back.i, tab.i)
    for k in ("psi", "W_co", "f_m"):
        assert getattr(back, k) == pytest.approx(getattr(tab, k), rel=1e-9)
    assert back.meta["case"] == "x.toml" and back.meta["x0_m"] == pytest.approx(12.6e-6)
    (tmp_path / "bad.csv").write_text("x,i,psi\n0,0,0\n")
    with pytest.raises(ValueError, match="header"):
        read_tables(tmp_path / "bad.csv")


@pytest.mark.parametrize("name", ["tables_bh.csv", "tables_linear.csv"])
def test_shipped_tables_span_the_issue_range_and_close_their_checks(name):
    tab = read_tables(ROOT / "data/fem" / name)
    assert tab.x[0] == 0 and tab.x[-1] >= 1e-2 and tab.i[-1] >= 95 / 54.5
    k = tab.i > 0
    # physics: psi grows with i (positive differential inductance) and falls with the gap
    assert np.all(np.diff(tab.psi, axis=1) > 0) and np.all(np.diff(tab.psi[:, k], axis=0) < 0)
    assert np.all(tab.f_m[:, k] > 0)
    # int psi di (monotone cubic on the current grid) against the FEM's co-energy: 1 %
    assert coenergy_integral(tab)[:, k] == pytest.approx(tab.W_co[:, k], rel=0.01)
    # table force -dW'/dx against the Maxwell-stress force: 3 % everywhere (measured on
    # the shipped B-H table: max 2.5 % at contact, median < 0.1 %)
    assert coenergy_force(tab)[:, k] == pytest.approx(tab.f_m[:, k], rel=0.03)


def test_cli_writes_table_and_provenance(tmp_path, capsys):
    out = tmp_path / "tab.csv"
    code = main(
        [
            "fem",
            "tables",
            str(ROOT / "data/fem/cases/default.toml"),
            "--set",
            "mesh.h_core=2e-3",
            "--set",
            "mesh.h_air=1.6e-2",
            "--set",
            "mesh.h_skin=1.5e-4",
            "--set",
            "materials.armature_model=bh",
            "--openings",
            "0,1e-4,1e-3",
            "--currents",
            "0,0.1,1",
            "--out",
            str(out),
        ]
    )
    assert code == 0
    tab = read_tables(out)
    assert tab.psi.shape == (3, 3) and tab.meta["armature_model"] == "bh"
    assert "--openings 0,1e-4,1e-3" in tab.meta["command"]
    assert "max_rel_diff_coenergy_force_vs_eggshell" in tab.meta["checks"]
    assert "fem tables: 3 openings x 3 currents" in capsys.readouterr().out


def test_cli_rejects_a_bad_grid(tmp_path, capsys):
    code = main(
        [
            "fem",
            "tables",
            str(ROOT / "data/fem/cases/default.toml"),
            "--currents",
            "0.1,0.05",
            "--out",
            str(tmp_path / "t.csv"),
        ]
    )
    assert code == 2
    err = capsys.readouterr().err
    assert "--currents" in err and "0.1,0.05" in err


@pytest.mark.slow
@pytest.mark.parametrize("name, bh", [("tables_bh.csv", True), ("tables_linear.csv", False)])
def test_shipped_tables_regenerate(name, bh):
    # the shipped table is what `selfsense fem tables` writes (its .json holds the command):
    # three of its openings, all currents, default mesh, recomputed to 1e-6
    tab = read_tables(ROOT / "data/fem" / name)
    ms = BH if bh else MaterialSpec()
    sel = [0, 7, tab.x.size - 1]
    new = static_tables(
        EcoreGeometry(), N, core_material(ms), armature_material(ms), tab.x[sel], tab.i, MeshSpec()
    )
    for k in ("psi", "psi_a", "W_co", "f_m"):
        assert getattr(new, k)[:, 1:] == pytest.approx(getattr(tab, k)[sel, 1:], rel=1e-6)


def _line_integral_linkage(P, A):
    """N times the flux through the cut of armature_flux_linkage by a line integral of
    B.n, B averaged over each element the cut crosses (independent of the nodal A_z)."""
    from fem.statics import armature_cut

    X, Y = P.tm.mesh.p
    xm, _, _ = armature_cut(P)
    ex, ey = X[P.tm.mesh.t], Y[P.tm.mesh.t]
    arm = P.tm.elements("armature")
    sel = arm[(ex[:, arm].min(0) <= xm) & (ex[:, arm].max(0) > xm)]
    dy = ey[:, sel].max(0) - ey[:, sel].min(0)
    return P.N * P.k * float(np.sum(P.element_B(A)[0, sel] * dy))


@pytest.mark.parametrize("x, rel", [(0.0, 2e-4), (1.6e-3, 2e-3)])
def test_armature_flux_linkage_matches_a_line_integral_of_b(x, rel):
    # psi_a (A_z difference across the armature at the window's mid-line) against the
    # line integral of B.n over the same cut with each element's mean B: they differ by
    # the mean's offset from the cut, O(h) (measured 4e-5 at contact, 4e-4 at 1.6 mm on
    # the shipped mesh); the bound is 5x that
    from dataclasses import replace

    from fem.assembly import make_problem
    from fem.mesh import build_mesh
    from fem.statics import solve_static

    ms = MaterialSpec()
    g = replace(EcoreGeometry(), x=x)
    P = make_problem(build_mesh(g, MeshSpec(h_skin=1e-4)), N, core_material(ms), armature_material(ms))
    r = solve_static(P, 0.0216)
    assert r.psi_a == pytest.approx(_line_integral_linkage(P, r.A), rel=rel)


@pytest.mark.parametrize("name", ["tables_linear.csv", "tables_bh.csv"])
def test_shipped_tables_carry_the_armature_flux_and_a_leakage_that_grows_with_the_gap(name):
    # psi_a after psi; the leakage share 1 - psi_a/psi is small at contact (measured
    # 0.19 % linear, -0.09..0.37 % B-H), grows with the opening (12 % at 1.5 mm, 59 % at
    # 10 mm) and psi_a increases with i (its inverse i_a is the coil's current function)
    with open(ROOT / "data/fem" / name) as fh:
        assert fh.readline().strip().split(",")[:4] == ["x", "i", "psi", "psi_a"]
    tab = read_tables(ROOT / "data/fem" / name)
    share = 1 - tab.psi_a[:, 1:] / tab.psi[:, 1:]
    assert np.all(np.abs(share[0]) < 0.005)
    assert np.all(np.diff(share.mean(axis=1)) > 0)
    assert 0.5 < share[-1].min() < 0.65
    assert np.all(np.diff(tab.psi_a, axis=1) > 0)


def test_a_table_without_the_armature_column_still_reads(tmp_path):
    # a table written before psi_a: read with psi_a NaN, the other columns as written
    from fem.tables import COLUMNS_V1

    tab = read_tables(ROOT / "data/fem/tables_linear.csv")
    X, I = np.meshgrid(tab.x, tab.i, indexing="ij")
    rows = np.column_stack([a.ravel() for a in (X, I, tab.psi, tab.W_co, tab.f_m, tab.newton_iterations)])
    np.savetxt(tmp_path / "old.csv", rows, delimiter=",", header=",".join(COLUMNS_V1), comments="")
    old = read_tables(tmp_path / "old.csv")
    assert np.all(np.isnan(old.psi_a)) and np.array_equal(old.psi, tab.psi)
    assert np.array_equal(old.f_m, tab.f_m)
