"""The eddy cells on the armature's flux (coil.cell_flux = "armature", cosim.lumped.coil_armature)
in the law, the monolithic reference and the kinematic replays, on synthetic tables with a
``psi_a`` column (the shipped linear table plus a leakage split)."""

import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import expm

from cosim.calibration import load_cell_flux, load_eddy
from cosim.errors import InputError
from cosim.lumped.coil import CoilParams
from cosim.lumped.coil_table import load_table_law
from cosim.lumped.constants import MU0
from cosim.lumped.eddy_cells import EddyCells
from cosim.lumped.replay import replay
from cosim.lumped.replay_activation import replay_activation
from cosim.reference import simulate
from cosim.scenario import load_scenario
from cosim.thesis_data import scenario

ROOT = Path(__file__).resolve().parents[2]
LIN = ROOT / "data/fem/tables_linear.csv"
CELLS = ROOT / "data/calibration/fem_solid_coilflux.toml"  # cells fitted on the coil flux (no cell_flux key)
DEMO = ROOT / "data/scenarios/ul1034_35in_solid_table.toml"
N, A_EQ, L_CORE, X0 = 870.0, 0.0016, 6.11e-5, 12.6e-6


def _with_psi_a(path: Path, psi_a) -> Path:
    """The shipped linear table with the column psi_a = psi_a(x, i, psi) after psi (in
    place of its own, if it has one; ``psi_a = None``: without the column)."""
    lines = LIN.read_text().splitlines()
    head = lines[0].split(",")
    keep = [k for k, name in enumerate(head) if name != "psi_a"]
    rows = [[line.split(",")[k] for k in keep] for line in lines[1:]]
    head = [head[k] for k in keep]
    if psi_a is None:
        out = [",".join(head)] + [",".join(c) for c in rows]
    else:
        out = [",".join(head[:3] + ["psi_a"] + head[3:])]
        for c in rows:
            out.append(",".join(c[:3] + [repr(float(psi_a(float(c[0]), float(c[1]), float(c[2]))))] + c[3:]))
    path.write_text("\n".join(out) + "\n")
    shutil.copy(LIN.with_suffix(".json"), path.with_suffix(".json"))
    return path


def _leak(x, i, psi):
    """psi_a = psi - L_l(x) i: a leakage inductance rising with the gap, from 0.3 to 0.6 of
    the table's smallest inductance (0.536 H at 10 mm), so psi_a increases with i."""
    return psi - 0.536 * (0.3 + 0.3 * x / 1e-2) * i


@pytest.fixture(scope="module")
def tables(tmp_path_factory):
    d = tmp_path_factory.mktemp("tables")
    return {
        "same": _with_psi_a(d / "same.csv", lambda x, i, psi: psi),
        "leak": _with_psi_a(d / "leak.csv", _leak),
        "none": _with_psi_a(d / "none.csv", None),
    }


def _coil(table, cells=True, flux="armature"):
    eddy = load_eddy(CELLS) if cells else EddyCells(np.zeros(0), np.zeros(0))
    return CoilParams(N, A_EQ, L_CORE, X0, 54.5, 1.58, eddy, load_table_law(table), cell_flux=flux)


def _states(coil, seed=0):
    # states off the DC balance: phi from 0.02 to 2 A worth of flux, cells lagging or
    # leading by up to 40 %, openings from contact to 8 mm
    rng = np.random.default_rng(seed)
    for _ in range(40):
        x = float(rng.choice([0.0, 3e-5, 2e-4, 1.3e-3, 8e-3]))
        phi = coil.flux_for_current(float(rng.uniform(0.02, 1.8)), x)
        yield phi, phi * rng.uniform(0.6, 1.4, coil.n_eddy), x


def test_psi_a_equal_psi_is_the_cells_on_the_coil_flux(tables):
    # oracle: psi_l = 0 makes phi_a = phi, the law with the cells on the coil's flux; both
    # are roots to ~1e-15 relative, so 1e-12 is rounding, not a model difference
    arm, coil = _coil(tables["same"]), _coil(tables["same"], flux="coil")
    for phi, phik, x in _states(coil):
        assert arm.current(phi, phik, x) == pytest.approx(coil.current(phi, phik, x), rel=1e-12)
        assert arm.force(phi, x, phik) == pytest.approx(coil.force(phi, x), rel=1e-12)
        assert arm.magnetic_energy(phi, phik, x) == pytest.approx(
            coil.magnetic_energy(phi, phik, x), rel=1e-12
        )
        assert arm.x_eddy(phi, phik, 0.0, x) == pytest.approx(coil.x_eddy(phi, phik), rel=1e-9, abs=1e-15)
        g_phi, g_x = coil.mmf_gradient(phi, x)
        d_phi, d_phik, d_x = arm.current_gradient(phi, phik, x)
        assert d_phi == pytest.approx((g_phi + coil.eddy.R_e.sum()) / N, rel=1e-12)
        assert d_phik == pytest.approx(-coil.eddy.R_e / N, rel=1e-12)
        assert d_x == pytest.approx(g_x / N, rel=1e-10, abs=1e-12 * abs(g_x / N) + 1e-300)


def test_without_cells_the_plain_table_law(tables):
    # oracle: no cells, i_a = i, psi = psi_l + psi_a = psi of the table (the leakage is the
    # difference of the two interpolants, so this holds between the knots too)
    arm, plain = _coil(tables["leak"], cells=False), _coil(LIN, cells=False, flux="coil")
    none = np.zeros(0)
    for phi, _, x in _states(plain, seed=1):
        assert arm.current(phi, none, x) == pytest.approx(plain.current(phi, none, x), rel=1e-12)
        assert arm.force(phi, x, none) == pytest.approx(plain.force(phi, x), rel=1e-12)
        assert arm.magnetic_energy(phi, none, x) == pytest.approx(
            plain.magnetic_energy(phi, none, x), rel=1e-12
        )


def test_the_law_solves_its_equations_and_derives_from_one_energy(tables):
    # the root: psi = psi_l(x, i) + N phi_a, N i = N i_a + sum theta, psi_a(x, i_a) = N phi_a;
    # W_mag's partial derivatives are i (in psi), -theta (in phi_k) and f_m (in x; f_m > 0
    # pulls the armature in, towards smaller x):
    # central differences at 1e-6 relative steps (truncation and rounding ~1e-9, bound 1e-6)
    coil = _coil(tables["leak"])
    law, Re = coil.law, coil.eddy.R_e
    for phi, phik, x in _states(coil, seed=2):
        st = coil.state(phi, phik, x)
        psi_l = law.psi(x, st.i) - law.arm.psi(x, st.i)
        assert psi_l + N * st.phi_a == pytest.approx(N * phi, rel=1e-13)
        assert law.arm.psi(x, st.i_a) == pytest.approx(N * st.phi_a, rel=1e-13)
        assert N * st.i == pytest.approx(N * st.i_a + np.sum(Re * (st.phi_a - phik)), rel=1e-12)
        W = lambda p, k, xx: coil.magnetic_energy(p, k, xx)  # noqa: E731
        h = 1e-6 * phi
        assert (W(phi + h, phik, x) - W(phi - h, phik, x)) / (2 * h * N) == pytest.approx(st.i, rel=1e-6)
        th = Re * (st.phi_a - phik)
        for k in range(phik.size):
            e = np.zeros_like(phik)
            e[k] = 1e-6 * phi
            dW = (W(phi, phik + e, x) - W(phi, phik - e, x)) / (2 * e[k])
            assert dW == pytest.approx(-th[k], rel=1e-6, abs=1e-6 * np.max(np.abs(th)))
        hx = 1e-6 * (x + law.x_ref)
        if x > 0:  # the spline is C2 inside the table
            f_fd = (W(phi, phik, x + hx) - W(phi, phik, x - hx)) / (2 * hx)
            assert coil.force(phi, x, phik) == pytest.approx(f_fd, rel=1e-6)
        # the gradient of the current against differences of the solve
        d_phi, d_phik, d_x = coil.current_gradient(phi, phik, x)
        i = lambda p, k, xx: coil.current(p, k, xx)  # noqa: E731
        assert (i(phi + h, phik, x) - i(phi - h, phik, x)) / (2 * h) == pytest.approx(d_phi, rel=1e-6)
        if x > 0:
            fd = (i(phi, phik, x + hx) - i(phi, phik, x - hx)) / (2 * hx)
            assert fd == pytest.approx(d_x, rel=1e-5, abs=1e-6 * abs(d_phi * phi) / (x + law.x_ref))


def _two_state(L_a, L_l, Re, Ge, R, V0, V1, t):
    """Closed form of the held coil with psi_a = L_a i_a, psi_l = L_l i and one cell after a
    step V0 -> V1 at t = 0 (from the DC state): linear in (phi_a, phi_1), M dy/dt = A y + b V."""
    # i = ((R_a + R_e) phi_a - R_e phi_1)/N with R_a = N^2/L_a; psi = L_l i + N phi_a
    Ra = N**2 / L_a
    ci = np.array([(Ra + Re) / N, -Re / N])  # i = ci @ y
    cpsi = L_l * ci + np.array([N, 0.0])  # psi = cpsi @ y
    M = np.vstack([cpsi, [0.0, 1.0]])
    A = np.vstack([-R * ci, [Re / Ge, -Re / Ge]])
    b = np.array([1.0, 0.0])
    y0 = np.full(2, N * V0 / R / (Ra))  # DC: i = i_a = V0/R, phi_a = phi_1 = L_a i / N
    K, f = np.linalg.solve(M, A), np.linalg.solve(M, b * V1)
    y_inf = -np.linalg.solve(K, f)
    ys = np.array([y_inf + expm(K * tt) @ (y0 - y_inf) for tt in t])
    return ys @ ci, ys @ cpsi


def test_held_step_response_against_the_two_state_closed_form(tmp_path):
    # leakage only, linear: psi_a = N^2 i / R_a(x), psi_l = L_l i (constant); held at
    # contact (a table knot: the spline is exact there). One cell, tau = 4 ms. The replay
    # integrates at rtol 1e-9: agreement to 1e-7 of the current's step.
    L_l, Re, Ge = 1.5, 2.0e6, 8.0e3
    x, cur = np.array([0.0, 2e-4, 1e-3, 1e-2]), np.linspace(0.0, 2.0, 5)
    L_a = MU0 * N**2 * A_EQ / (L_CORE + X0 + x)
    rows = [[xj, i, (La + L_l) * i, La * i] for xj, La in zip(x, L_a) for i in cur]
    path = tmp_path / "lin.csv"
    np.savetxt(path, rows, delimiter=",", header="x,i,psi,psi_a", comments="", fmt="%.17g")
    eddy = EddyCells(np.array([Re]), np.array([Ge]))
    coil = CoilParams(N, A_EQ, L_CORE, X0, 54.5, 1.58, eddy, load_table_law(path), cell_flux="armature")
    R, V0, V1 = 500.0 + 54.5, 12.0, 60.0
    t = np.linspace(-2e-3, 0.03, 321)
    rep = replay(coil, t, np.zeros_like(t), lambda tt: V1 if tt > 0 else V0, 500.0, breaks=(0.0,))
    after = t > 0
    i_cf, psi_cf = _two_state(L_a[0], L_l, Re, Ge, R, V0, V1, t[after])
    step = (V1 - V0) / R
    assert np.max(np.abs(rep["i"][after] - i_cf)) < 1e-7 * step
    assert np.max(np.abs(rep["psi"][after] - psi_cf)) < 1e-7 * np.ptp(psi_cf)
    assert rep["i"][~after] == pytest.approx(V0 / R, rel=1e-9)
    # the cell slows the rise against the coil with its cell relaxed (phi_1 = phi_a)
    no_cell = replace(coil, eddy=EddyCells(np.zeros(0), np.zeros(0)))
    fast = replay(no_cell, t, np.zeros_like(t), lambda tt: V1 if tt > 0 else V0, 500.0, breaks=(0.0,))
    k = np.searchsorted(t, 2e-3)
    assert rep["i"][k] > fast["i"][k]  # the cell's MMF adds to i at a rising flux


def _sc(table, **over):
    # the demo 70 ms earlier (its pull from 10 ms, theta0 = V_sb given instead of learned
    # from the first 50 ms): released at 17.5 ms, activated at 19 ms, restored at 44 ms
    base = {"load.t_start": 0.01, "detector.theta0": 2.725, "run.stop_time": 0.045}
    sets = [f"coil.table={table}", "coil.cell_flux=armature"]
    return load_scenario(DEMO, sets + [f"{k}={v}" for k, v in {**base, **over}.items()])


@pytest.mark.parametrize(
    "case",
    [
        dict(),  # the demo: released, pulled 0.13 mm, recovered by the direct activation
        dict(**{"circuit.activation": "inductor", "circuit.L_s": 2.0, "circuit.i_2": 0.4}),
        dict(
            **{
                "circuit.activation": "none",
                "circuit.suppression": "clamp",
                "circuit.V_clamp": 3.0,
                "circuit.Z_x": 1100.0,
                "load.kind": "step",
                "load.F": 16.0,
                "load.t_start": 0.01,
                "coil.m_door": 0.0,
                "detector.method": "none",
                "run.stop_time": 0.03,
            }
        ),
    ],
    ids=["moving", "inductor", "suppressed"],
)
def test_energy_books_close(tables, case):
    # supply = ohmic + eddy + magnetic + mechanical (+ inductor, spark, suppression) to 1e-6
    # of E_supply (the table coil's bound; the integrator runs at rtol 1e-10)
    res = simulate(_sc(tables["leak"], **case))
    s = res.summary
    assert s["x_max"] > 2e-5 and s["E_eddy"] > 0
    assert abs(s["energy_residual"]) < 1e-6 * s["E_supply"]
    if "circuit.suppression" in case:
        assert s["E_suppression"] > 0 and np.min(res.columns["V_sens"]) == pytest.approx(-3.0, rel=1e-6)


def test_runs_with_psi_a_equal_psi_repeat_the_coil_flux_runs(tables):
    # the whole demo and its replay: the same equations, so the same run but for the
    # integrator's rounding (measured 2e-11 of each signal's largest value; bound 1e-9)
    sc = _sc(tables["same"])
    a = simulate(sc)
    sc["coil"]["cell_flux"] = "coil"
    b = simulate(sc)
    for k in ("i", "V_sens", "psi", "x", "f_m", "x_eddy", "W_mag"):
        assert np.max(np.abs(a.columns[k] - b.columns[k])) < 1e-9 * np.max(np.abs(b.columns[k])), k
    t, x = a.time, a.columns["x"]
    arm = _coil(tables["same"])
    circ = {
        "V_sup": 12.2,
        "Z_x": 189.5,
        "activation": "inductor",
        "V_up": 0.0,
        "R_on": 0.2,
        "C": 1e-3,
        "V_C0": 0.0,
        "L_s": 2.0,
        "i_2": 0.3,
        "R_s": 5.0,
        "junction": "flux",
    }
    sel = (t > 0.015) & (t < 0.03)  # the release, the inductor joined at 19 ms
    t, x, v = t[sel], x[sel], a.columns["v"][sel]
    t_act = float(t[np.searchsorted(t, 0.019)])
    ra = replay_activation(arm, t, x, circ, t_act, v=v)
    rb = replay_activation(replace(arm, cell_flux="coil"), t, x, circ, t_act, v=v)
    # two integrations at the replay's rtol 1e-9: they part by its tolerance (measured
    # 6.6e-8 of the largest current), bound 3e-7
    for k in ("i", "V_sens", "psi", "f_m", "x_eddy"):
        assert np.max(np.abs(ra[k] - rb[k])) < 3e-7 * np.max(np.abs(rb[k])), k


def test_scenario_key_and_errors(tables, tmp_path):
    # the calibration's [eddy] cell_flux is the default; the scenario's key wins
    cal = tmp_path / "arm.toml"
    cal.write_text(CELLS.read_text().replace("[eddy]", '[eddy]\ncell_flux = "armature"'))
    assert load_cell_flux(cal) == "armature" and load_cell_flux(CELLS) == "coil"
    sc = load_scenario(DEMO, [f"coil.table={tables['leak']}", f"coil.calibration={cal}"])
    assert sc["coil"]["cell_flux"] == "armature"
    sc = load_scenario(
        DEMO, [f"coil.table={tables['leak']}", f"coil.calibration={cal}", "coil.cell_flux=coil"]
    )
    assert sc["coil"]["cell_flux"] == "coil"
    # the demo's solid scenario: the calibration's [eddy] cell_flux (fem_solid.toml)
    assert load_scenario(DEMO)["coil"]["cell_flux"] == "armature"
    with pytest.raises(InputError, match="coil.cell_flux.*'coil', 'armature'"):
        load_scenario(DEMO, ["coil.cell_flux=leakage"])
    with pytest.raises(InputError, match=r"coil\.table.*psi_a"):
        load_scenario(DEMO, [f"coil.table={tables['none']}", "coil.cell_flux=armature"])
    with pytest.raises(InputError, match="coil.cell_flux.*analytic"):
        scenario("t", coil={"cell_flux": "armature", "eddy": "calibration", "calibration": str(CELLS)})
    with pytest.raises(InputError, match="coil.cell_flux.*curve"):
        curve = tmp_path / "curve.csv"
        curve.write_text("time,x_eddy\n0,0\n1,1e-5\n")
        scenario(
            "t",
            coil={
                "model": "table",
                "table": str(tables["leak"]),
                "cell_flux": "armature",
                "eddy": "curve",
                "eddy_curve": str(curve),
            },
        )
    with pytest.raises(ValueError, match="psi_a"):
        CoilParams(N, A_EQ, L_CORE, X0, 54.5, 1.58, law=load_table_law(tables["none"]), cell_flux="armature")
    bad = tmp_path / "bad.csv"
    bad.write_text("x,i,psi,psi_a\n0,0,0,0\n0,1,1,-1\n1e-3,0,0,0\n1e-3,1,0.5,0.4\n")
    with pytest.raises(ValueError, match="bad.csv.*psi_a must increase"):
        load_table_law(bad)


def test_a_table_whose_armature_links_more_than_the_coil_is_refused(cli, tmp_path):
    # psi_a 5 % above psi beyond 1 mm (a wrong column) is refused for the armature-flux
    # cells, naming the file, the key and the allowed floor (-1 % of psi; the shipped B-H
    # table's most negative share is -0.086 %), with no result folder; 0.5 % above psi is
    # within the floor, and the coil-flux law does not read psi_a at all
    over = tmp_path / "over.csv"
    _with_psi_a(over, lambda x, i, psi: psi * (1.05 if x > 1e-3 else 0.9))
    near = tmp_path / "near.csv"
    _with_psi_a(near, lambda x, i, psi: psi * 1.005)
    assert load_table_law(near).negative_leakage() is None
    x, i, share = load_table_law(over).negative_leakage()
    assert x > 1e-3 and i > 0 and share == pytest.approx(-0.05, rel=1e-9)
    with pytest.raises(InputError, match=r"coil\.table.*>= -1 % of psi.*-5 %"):
        load_scenario(DEMO, [f"coil.table={over}", "coil.cell_flux=armature"])
    assert load_scenario(DEMO, [f"coil.table={over}", "coil.cell_flux=coil"])["coil"]["cell_flux"] == "coil"
    with pytest.raises(ValueError, match="leakage psi - psi_a is -5 %"):
        CoilParams(N, A_EQ, L_CORE, X0, 54.5, 1.58, law=load_table_law(over), cell_flux="armature")
    out = tmp_path / "run"
    code, _, err = cli("run", DEMO, "--set", f"coil.table={over}", "--out", out)
    assert code == 2 and "coil.table" in err and str(DEMO.name) in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_the_fmu_engine_takes_the_key_or_refuses_it(tables):
    # selfsense run: a coil FMU with the parameter cell_flux gets its code (armature = 1);
    # one without it refuses "armature" rather than run the cells on the coil's flux
    from cosim.fmu_keys import fmu_variables
    from cosim.fmu_system import lock_system

    sc = _sc(tables["leak"])
    if "coil.cell_flux" in fmu_variables():
        assert lock_system(sc).params["coil"]["cell_flux"] == 1
    else:
        with pytest.raises(InputError, match="coil.cell_flux"):
            lock_system(sc)
    sc["coil"]["cell_flux"] = "coil"
    assert lock_system(sc).params["coil"].get("cell_flux", 0) == 0


def test_validate_takes_the_calibrations_cell_flux(tables, tmp_path, monkeypatch):
    # selfsense validate: cells fitted on the armature's flux run so on the table coil
    # (also from a spacer opening: the shifted law keeps psi_a); the analytic coil has no
    # armature flux, so its row is left out
    import cosim.validate as val

    cal = tmp_path / "arm.toml"
    cal.write_text(CELLS.read_text().replace("[eddy]", '[eddy]\ncell_flux = "armature"'))
    monkeypatch.setattr(val, "TABLE", tables["leak"])
    monkeypatch.setitem(val.CELLS, "solid", cal)
    case = {"coil": {"N": N, "A_eq": A_EQ, "l": L_CORE, "x0": X0, "R_c": 54.5, "m": 1.58}}
    x_s = float(load_table_law(tables["leak"]).x[3])
    for spacer in (0.0, x_s):
        c = val._coil("solid", "table+cells", spacer, case)
        assert c.cell_flux == "armature" and c.law.arm is not None
    # the analytic law has no psi_a: it takes the cells fitted on the coil's flux
    assert val._coil("solid", "analytic+cells", 0.0, case).cell_flux == "coil"
    assert val._coil("solid", "table", 0.0, case).cell_flux == "coil"  # no cells
