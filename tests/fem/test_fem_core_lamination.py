"""Core lamination (``materials.core``): conductivity, mesh grading, exact laminated limit."""

from pathlib import Path

import numpy as np
import pytest

from fem.build import MaterialSpec, build_problem, core_material
from fem.errors import MaterialError
from fem.geometry import EcoreGeometry
from fem.mesh import MeshSpec, skin_depth
from fem.transient import run_transient

REPO = Path(__file__).resolve().parents[2]
COARSE = MeshSpec(h_core=3e-3, h_air=2e-2, h_skin=1.5e-4)
FAST = [
    "mesh.h_core=2e-3",
    "mesh.h_air=1.6e-2",
    "mesh.h_skin=2.5e-4",
    "mesh.skin_time=4e-3",
    "run.stop_time=0.012",
    "solver.step=4e-4",
    "run.output_interval=4e-4",
    "materials.armature=solid",
    "solver.tolerance=0",  # the fixed steps the baseline was written with
]


@pytest.mark.parametrize(
    "name, case, core",
    [
        ("separation", "separation", ()),
        ("separation", "separation", ("materials.core=laminated",)),
        ("switch_on", "default", ("materials.core=laminated",)),
    ],
)
def test_laminated_core_reproduces_the_code_before_core_lamination(name, case, core):
    # baseline written by the code at b01454d (core conductivity hard-coded to 0):
    # a laminated core must give the same mesh and the same results. The fixed-armature
    # step (the switch-on case) now solves with another fill-reducing ordering and
    # evaluates its outputs on their supports, and the moving step factorises the gap
    # band in its modes along X (fem.band_modes), which moves the results by rounding
    # amplified by the system's conditioning (measured 1.3e-11 and 1.8e-11 relative):
    # 1e-10 of each column's largest value.
    from cosim.fem_case import load_case, simulate

    base = np.load(REPO / "tests" / "fem" / "data" / "laminated_core_baseline.npz")
    fr = simulate(load_case(REPO / "data" / "fem" / "cases" / f"{case}.toml", FAST + list(core)))
    for k in ("i", "V_sens", "psi", "P_eddy"):
        ref = base[f"{name}_{k}"]
        assert np.allclose(fr.table[k], ref, rtol=0, atol=1e-10 * np.abs(ref).max()), k


@pytest.mark.parametrize("core, factor", [("laminated", 0.0), ("partial", 0.25), ("solid", 1.0)])
def test_assembled_conductivity_is_the_core_area_times_sigma(core, factor):
    # int sigma * 1 * 1 over the half model = sigma_core S_core + sigma_arm S_arm exactly
    # (constant integrands on rectangles: the quadrature is exact, so 1e-12 is rounding)
    g = EcoreGeometry()
    ms = MaterialSpec(armature="laminated", core=core, partial_factor=0.25, core_sigma=5e6)
    P = build_problem(g, 870, ms, COARSE)
    one = np.ones(P.ndof)
    S_core = sum((b.x1 - b.x0) * (b.y1 - b.y0) for b in (g.centre_leg, g.outer_leg, g.back_iron))
    assert float(one @ (P.M @ one)) == pytest.approx(factor * 5e6 * S_core, rel=1e-12, abs=1e-9)
    assert core_material(ms).sigma == pytest.approx(factor * 5e6)


def _current_step_psi(core, h, n):
    # a current step (source resistance 1e9 ohm: the coil current falls short of I by
    # (dpsi/dt) / 1e9), laminated armature: only the core conducts
    P = build_problem(
        EcoreGeometry(), 870, MaterialSpec(armature="laminated", core=core, partial_factor=0.1), COARSE
    )
    R, I = 1e9, 0.02
    res = run_transient(P, lambda t: I * (R + 54.5), 54.5, R, h, n, force=False)
    return res.columns["psi"]


def test_partial_core_is_the_solid_core_with_reduced_conductivity_in_time():
    # M dA/dt + K A = c I: with sigma -> 0.1 sigma the solution at t equals the solid
    # one at 10 t (similarity of the diffusion equation; BDF2 with the step scaled by
    # 0.1 is the same discrete system). 1e-4: the current-source approximation.
    solid = _current_step_psi("solid", 1e-3, 12)
    partial = _current_step_psi("partial", 1e-4, 12)
    lam = _current_step_psi("laminated", 1e-4, 3)
    assert np.allclose(partial, solid, rtol=1e-4)
    # the conducting core delays the flux; the laminated core has it at once (statics;
    # 1e-3: in the first step dpsi/dt = 4e3 V holds the current 2e-4 below I)
    assert solid[1] < 0.9 * solid[-1] and lam[1] == pytest.approx(lam[-1], rel=1e-3)


def test_conducting_core_grades_the_mesh_at_its_surfaces():
    g = EcoreGeometry()
    lam = build_problem(g, 870, MaterialSpec(core="laminated"), COARSE).tm
    sol = build_problem(g, 870, MaterialSpec(core="solid"), COARSE).tm
    # the element at each core surface: h_skin grown over its own length (at most
    # 1 + growth times h_skin), within the core's skin depth / per_skin at skin_time
    lim = min((1 + COARSE.growth) * COARSE.h_skin, skin_depth(680.0, 7e6, COARSE.skin_time) / COARSE.per_skin)
    for x in (g.w_centre_half, g.w_centre_half + g.w_window, g.x_outer):
        k = int(np.argmin(abs(sol.xs - x)))
        assert sol.xs[k] == pytest.approx(x)
        assert max(np.diff(sol.xs)[k - 1], np.diff(sol.xs)[k]) <= lim
        kl = int(np.argmin(abs(lam.xs - x)))
        if x != g.x_outer:  # the laminated core: coarse there (h_core / 2)
            assert np.diff(lam.xs)[kl - 1] > 3 * lim
    for y in (g.h_window, g.y_top):
        k = int(np.argmin(abs(sol.ys - y)))
        assert np.diff(sol.ys)[k - 1] <= lim
    assert sol.mesh.t.shape[1] > lam.mesh.t.shape[1]


def test_core_skin_depth_refuses_a_coarse_mesh():
    from fem.errors import MeshError

    d = skin_depth(680.0, 7e6, 1e-3)
    spec = MeshSpec(h_core=3e-3, h_air=2e-2, h_skin=0.9 * d)  # fine for neither part
    with pytest.raises(MeshError, match="core skin depth"):
        build_problem(EcoreGeometry(), 870, MaterialSpec(armature="laminated", core="solid"), spec)
    with pytest.raises(MaterialError, match="core lamination"):
        MaterialSpec(core="woven")


def test_solid_core_keeps_the_energy_books():
    from cosim.fem_case import load_case, simulate

    fr = simulate(
        load_case(
            REPO / "data" / "fem" / "cases" / "default.toml",
            FAST + ["materials.core=solid", "solver.step=2e-4"],
        )
    )
    eb = fr.res.energy_balance()
    # 2 %: the same first-order time-step error as the laminated core at this step
    assert abs(eb["rel_mismatch"]) < 0.02 and fr.table["P_eddy"].max() > 0


@pytest.mark.parametrize(
    "setting, words",
    [
        ("materials.core=woven", ["materials.core", "'woven'", "laminated"]),
        ("materials.core_sigma=-1.0", ["materials.core_sigma", "-1.0", ">= 0"]),
        ("materials.core_sigma=1e9", ["materials.core_sigma", "1000000000.0", "<= 6e+07"]),
    ],
)
def test_bad_core_values_exit_2(cli, tmp_path, setting, words):
    case = REPO / "data" / "fem" / "cases" / "default.toml"
    code, text, err = cli("fem", "run", case, "--out", tmp_path / "bad", "--set", setting)
    assert code == 2 and "Traceback" not in err and len(err.strip().splitlines()) == 1
    for w in words:
        assert w in err, (w, err)
    assert "--set" in err


def test_bad_core_in_a_case_file_names_the_file(cli, tmp_path):
    text = (REPO / "data" / "fem" / "cases" / "separation.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace('armature = "solid"', 'armature = "solid"\ncore = "sintered"'))
    code, _, err = cli("fem", "run", bad, "--out", tmp_path / "out")
    assert code == 2 and "bad.toml" in err and "materials.core = 'sintered'" in err
