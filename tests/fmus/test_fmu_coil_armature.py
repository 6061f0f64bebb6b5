"""The coil FMU's eddy cells on the armature's flux (``cell_flux = armature``), driven
through raw FMI calls (FMPy's low-level API, tests/fmus/fmu_master.py) with synthetic
``psi_a`` columns added to data/fem/tables_linear.csv.

Oracles: with ``psi_a = psi`` (no leakage) the law is the ``cell_flux = coil`` law with
the same cells; with no cells it is the plain table law of ``psi``; on any table the
energy books close (``i dpsi/dt = dW_mag/dt + P_eddy + f_m v``)."""

from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmu_master import Slave, run
from fmu_master3 import Slave3

ROOT = Path(__file__).resolve().parents[2]
LINEAR = ROOT / "data/fem/tables_linear.csv"
H = 1e-4
OUT = ["i", "V_sens", "x", "v", "psi", "f_m", "W_mag", "x_eddy", "P_eddy", "E_eddy", "E_ohm", "W_mech", "q"]
# four cells on the coil's flux (the earlier solid calibration, fem_solid_coilflux.toml; A/Wb, S)
R_E = [5611133.34, 116834.926, 13643.1378, 2972.89917]
G_E = [45.0688528, 134.153853, 473.690285, 823.296948]


def rel(a, b):
    """Max-norm error relative to the signal's size."""
    return float(np.max(np.abs(np.asarray(a) - b)) / max(np.max(np.abs(b)), 1e-300))


def table(tmp_path, name, psi_a):
    """tables_linear.csv's x, i, psi with the column psi_a = psi_a(x, i, psi)."""
    d = np.genfromtxt(LINEAR, delimiter=",", names=True)
    path = tmp_path / f"{name}.csv"
    cols = np.column_stack([d["x"], d["i"], d["psi"], psi_a(d["x"], d["i"], d["psi"])])
    np.savetxt(path, cols, delimiter=",", header="x,i,psi,psi_a", comments="", fmt="%.17g")
    return path


@pytest.fixture(scope="module")
def tables(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("armature_tables")
    return {
        "same": table(tmp, "same", lambda x, i, psi: psi),
        "scaled": table(tmp, "scaled", lambda x, i, psi: 0.8 * psi),
        # a constant leakage inductance 20 mH (the table's L(x) is 0.2 H and more)
        "leak": table(tmp, "leak", lambda x, i, psi: psi - 0.02 * i),
    }


def params(path, cells=4, cell_flux=0, rtol=1e-10):
    p = {
        "table_file": str(path),
        "n_e": cells,
        "x0": 12.6e-6,
        "rtol": rtol,
        "initial": 1,
        "cell_flux": cell_flux,
    }
    for k in range(cells):
        p[f"R_e[{k + 1}]"], p[f"G_e[{k + 1}]"] = R_E[k], G_E[k]
    return p


def drive(V=12.0, R=500.0, F=300.0, L=0.0, V_s=0.0):
    """Switch-on from zero current, the armature pulled off at 10 ms, the source off at
    20 ms; with L > 0 a 10 mA inductor joins at 15 ms."""
    inputs = {
        "V_th": lambda t: V if t < 0.02 - 1e-12 else 0.0,
        "R_th": R,
        "F_ex": lambda t: F if t >= 0.01 - 1e-12 else 0.0,
        "V_s": V_s,
    }
    if L:
        inputs.update(L_th=lambda t: L if t >= 0.015 - 1e-12 else 0.0, i_join=0.01)
    return inputs


@pytest.mark.parametrize("L", [0.0, 0.2])
def test_no_leakage_is_the_coil_flux_law(fmu_paths, tables, L):
    # psi_a = psi: psi_l = 0 exactly (the difference law's data are 0), so phi_a = phi and
    # i = i_a + sum theta / N is today's (N i_s + sum theta) / N to rounding, i_a the
    # inverse of the same table (the root's Newton refines the inverse's 1e-14 in its
    # cubic's parameter). A moving run (and an inductor junction) at rtol 1e-10 keeps that
    # at 1e-12 (measured 2.7e-13 on i), P_eddy at 1e-11: it is the square of theta, a
    # difference of cell fluxes near relaxation (measured 2.9e-12)
    coil = run(fmu_paths["coil"], 0.03, H, OUT, params=params(tables["same"]), inputs=drive(L=L))[1]
    arm = run(fmu_paths["coil"], 0.03, H, OUT, params=params(tables["same"], cell_flux=1), inputs=drive(L=L))[
        1
    ]
    assert coil["x"].max() > 1e-2  # the armature flies off
    for k in OUT:
        assert rel(arm[k], coil[k]) < (1e-11 if k == "P_eddy" else 1e-12), (k, rel(arm[k], coil[k]))


@pytest.mark.parametrize("L", [0.0, 0.2])
def test_no_cells_is_the_plain_table_law(fmu_paths, tables, L):
    # without cells i = i_a(N phi_a) and psi_l(x, i) + psi_a(x, i) = psi(x, i) of the
    # interpolants: the current is the inverse of the psi table, whatever the leakage; the
    # root is solved to rounding (measured 2e-15)
    plain = run(fmu_paths["coil"], 0.03, H, OUT, params=params(LINEAR, cells=0), inputs=drive(L=L))[1]
    arm = run(fmu_paths["coil"], 0.03, H, OUT, params=params(tables["leak"], 0, 1), inputs=drive(L=L))[1]
    for k in OUT:
        if np.max(np.abs(plain[k])) > 0.0:
            assert rel(arm[k], plain[k]) < 1e-12, (k, rel(arm[k], plain[k]))


@pytest.mark.parametrize("name", ["scaled", "leak"])
@pytest.mark.parametrize("V, R, F, V_s", [(12.0, 500.0, 300.0, 0.0), (24.0, 100.0, 100.0, 0.7)])
def test_energy_books_close(fmu_paths, tables, name, V, R, F, V_s):
    # V_th q_s = E_ohm + E_eddy + W_mag change + W_mech + E_suppression on every row: the
    # magnetic energy, force and cell loss are consistent with the current of the root.
    # The books are quadratures of the integrated state: they close to the integrator's
    # tolerance (measured 7e-10 to 2.6e-8 of the supply energy at rtol 1e-10, the largest
    # with the diode conducting); 1e-6 is the bound
    names = ["q_s", "E_ohm", "E_eddy", "W_mag", "W_mech", "E_suppression", "x"]
    p = params(tables[name], cell_flux=1)
    t, r = run(fmu_paths["coil"], 0.03, H, names, params=p, inputs=drive(V, R, F, V_s=V_s))
    V_th = np.where(t < 0.02 - 1e-12, V, 0.0)
    E_supply = np.concatenate([[0.0], np.cumsum(V_th[:-1] * np.diff(r["q_s"]))])
    books = (
        E_supply - r["E_ohm"] - r["E_eddy"] - (r["W_mag"] - r["W_mag"][0]) - r["W_mech"] - r["E_suppression"]
    )
    assert r["x"].max() > 5e-3 and r["E_eddy"][-1] > 1e-3 * E_supply[-1]  # it moves, the cells work
    assert np.max(np.abs(books)) < 1e-6 * E_supply[-1]
    if V_s:
        assert r["E_suppression"][-1] > 0.0  # the diode conducted after the switch-off


def test_the_cells_see_the_armature_flux(fmu_paths, tables):
    # the same table and cells: with 20 % of the flux as leakage (psi_a = 0.8 psi) the
    # cells see a smaller flux; the stand-by state relaxes them on phi_a (no eddy MMF at t = 0)
    p = dict(params(tables["scaled"], cell_flux=1), initial=0, x_start=1e-3)
    s = Slave(fmu_paths["coil"], params=p, inputs={"V_th": 12.0, "R_th": 500.0, "F_ex": 1e6})
    i, x_eddy, P_eddy = s.get("i", "x_eddy", "P_eddy")
    s.free()
    assert i == pytest.approx(12.0 / 554.5, rel=1e-13)
    assert abs(x_eddy) < 1e-15 and abs(P_eddy) < 1e-15
    a = run(fmu_paths["coil"], 0.03, H, OUT, params=params(tables["scaled"], cell_flux=1), inputs=drive())[1]
    c = run(fmu_paths["coil"], 0.03, H, OUT, params=params(tables["scaled"], cell_flux=0), inputs=drive())[1]
    assert rel(a["i"], c["i"]) > 1e-2  # a different law, not a rounding


def test_psi_a_column_is_ignored_by_the_coil_flux_law(fmu_paths, tables):
    # an old table (no psi_a) and the same table with the column: bit for bit the same
    a = run(fmu_paths["coil"], 0.03, H, OUT, params=params(LINEAR), inputs=drive())[1]
    b = run(fmu_paths["coil"], 0.03, H, OUT, params=params(tables["scaled"]), inputs=drive())[1]
    for k in OUT:
        assert np.array_equal(a[k], b[k]), k


def _init_error(path, p):
    s = Slave(path, params=p, initialize=False)
    with pytest.raises(FMICallException):
        s.fmu.exitInitializationMode()
    return " ".join(m[2] for m in s.messages)


def test_missing_psi_a_column_fails_at_initialisation(fmu_paths, tmp_path):
    # a table as `selfsense fem tables` wrote it before the psi_a column (x, i, psi, ...)
    d = np.genfromtxt(LINEAR, delimiter=",", names=True)
    old = tmp_path / "no_psi_a.csv"
    cols = np.column_stack([d["x"], d["i"], d["psi"], d["W_co"], d["f_m"]])
    np.savetxt(old, cols, delimiter=",", header="x,i,psi,W_co,f_m", comments="", fmt="%.17g")
    text = _init_error(fmu_paths["coil"], params(old, cell_flux=1))
    assert "cell_flux = armature needs the column 'psi_a'" in text and str(old) in text


def test_bad_armature_settings_are_refused(fmu_paths, tmp_path):
    bad = table(tmp_path, "bad", lambda x, i, psi: psi * (1.0 - 0.99 * (i > 0.5)))  # falls with i
    assert "psi_a must be 0 at i = 0 and increase with i" in _init_error(
        fmu_paths["coil"], params(bad, cell_flux=1)
    )
    # psi_a above psi by 5 % (a wrong column; the floor is -1 % of psi, the shipped B-H
    # table's most negative share -0.086 %): refused, naming the file and the floor
    over = table(tmp_path, "over", lambda x, i, psi: psi * 1.05)
    text = _init_error(fmu_paths["coil"], params(over, cell_flux=1))
    assert (
        "leakage share (psi - psi_a) / psi is -0.05" in text
        and "allowed: >= -0.01" in text
        and str(over) in text
    )
    Slave(
        fmu_paths["coil"], params=params(table(tmp_path, "near", lambda x, i, psi: psi * 1.005), cell_flux=1)
    )
    analytic = {"cell_flux": 1, "n_e": 1}
    assert "needs a table_file" in _init_error(fmu_paths["coil"], analytic)
    curve = tmp_path / "curve.csv"
    curve.write_text("time,x_eddy\n0,0\n1,1e-5\n")
    p = dict(
        params(table(tmp_path, "ok", lambda x, i, psi: psi), cells=0, cell_flux=1), eddy_curve_file=str(curve)
    )
    assert "not with an eddy_curve_file" in _init_error(fmu_paths["coil"], p)


def test_fmi3_build_bitwise_as_fmi2(fmu3_paths, fmu_paths, tables):
    # the same object code behind both layers: the same doubles at every point
    p, inputs = params(tables["leak"], cell_flux=1), drive(L=0.2)
    t2, r2 = run(fmu_paths["coil"], 0.03, H, OUT, params=p, inputs=inputs)
    t3, r3 = run(fmu3_paths["coil"], 0.03, H, OUT, params=p, inputs=inputs, slave=Slave3)
    assert np.array_equal(t2, t3)
    for k in OUT:
        assert np.array_equal(r2[k], r3[k]), k


def test_restored_state_steps_bit_for_bit(fmu_paths, tables):
    # the last root (the start of the next one) is part of the FMU state: a run restored
    # from fmi2GetFMUstate re-steps to the same bits, after other steps in between
    names = ["i", "x", "psi", "f_m", "W_mag", "x_eddy"]
    s = Slave(
        fmu_paths["coil"], params=params(tables["leak"], cell_flux=1), inputs={"V_th": 12.0, "R_th": 500.0}
    )
    for _ in range(50):
        s.step(H)
    s.set(F_ex=300.0)
    state = s.fmu.getFMUstate()
    first = []
    for _ in range(40):
        s.step(H)
        first.append(s.get(*names))
    s.set(F_ex=50.0)  # elsewhere, then back
    for _ in range(7):
        s.step(H)
    s.fmu.setFMUstate(state)
    s.t -= 47 * H
    s.set(F_ex=300.0)
    again = []
    for _ in range(40):
        s.step(H)
        again.append(s.get(*names))
    s.fmu.freeFMUstate(state)
    s.free()
    assert np.ptp(np.array(first)[:, 1]) > 1e-4  # it moves
    assert np.array_equal(np.array(first), np.array(again))


@pytest.mark.parametrize("junction", [0, 1])
def test_inductor_junction_rules_hold(fmu_paths, tables, junction):
    # the supplementary inductor (L 0.2 H, 50 mA) joins a 12 V stand-by at 15 ms: the flux
    # rule keeps psi + L i, the energy rule W_mag + L i^2 / 2 (E_join = 0), to rounding
    p = dict(params(tables["leak"], cell_flux=1), junction=junction)
    s = Slave(fmu_paths["coil"], params=p, inputs={"V_th": 12.0, "R_th": 500.0})
    for _ in range(150):
        s.step(H)
    psi0, i0, W0 = s.get("psi", "i", "W_mag")
    s.set(L_th=0.2, i_join=0.05)
    psi1, i1, W1, E_join = s.get("psi", "i", "W_mag", "E_join")
    s.free()
    assert i1 > 2 * i0  # the inductor's current joined
    if junction == 0:
        assert psi1 + 0.2 * i1 == pytest.approx(psi0 + 0.2 * 0.05, rel=1e-14)
        assert E_join > 0.0
    else:
        assert W1 + 0.1 * i1**2 == pytest.approx(W0 + 0.1 * 0.05**2, rel=1e-12)
        assert abs(E_join) < 1e-12 * W0


# each table with one drive: the reference's 6-cell armature law at rtol 1e-10 costs
# about 30 s a run, so the two other pairings are left out
@pytest.mark.parametrize("name, V, F", [("scaled", 12.0, 300.0), ("leak", 95.0, 0.0)])
def test_matches_the_reference(fmu_paths, tables, name, V, F):
    # the FMU alone with a constant drive (no coupling error) against the monolithic
    # reference's armature law (cosim.lumped.coil_armature, its own root in i_a): a
    # switch-on from zero current pulled off by 300 N at 10 ms, and a 95 V activation.
    # Both integrate tightly (reference rtol 1e-10, FMU 1e-12): 1e-6 relative is the
    # required bound (measured <= 3e-10)
    from cosim.reference import coil_from_scenario, simulate
    from cosim.thesis_data import scenario

    Z = 500.0 if V == 12.0 else 0.0
    coil_sc = {
        "x0": 12.6e-6,
        "eddy": "calibration",
        "calibration": str(ROOT / "data/calibration/fem_solid.toml"),
        "model": "table",
        "table": str(tables[name]),
        "cell_flux": "armature",
    }
    sc = scenario(
        "t",
        run={"stop_time": 0.03, "output_interval": H, "initial": "zero"},
        coil=coil_sc,
        circuit={"V_sup": V, "Z_x": Z, "activation": "none"},
        detector={"method": "none"},
        load={"kind": "step", "F": F, "t_start": 0.01},
    )
    ref = simulate(sc)
    coil = coil_from_scenario(sc["coil"])
    # the calibration's own cells (set below), not the four of R_E
    p = dict(params(tables[name], cells=0, cell_flux=1, rtol=1e-12), initial=1, n_e=coil.n_eddy)
    p.update(
        N=coil.N, A_eq=coil.A_eq, l=coil.l, x0=coil.x0, R_c=coil.R_c, m=coil.m, table_x_ref=coil.law.x_ref
    )
    for k in range(coil.n_eddy):
        p[f"R_e[{k + 1}]"], p[f"G_e[{k + 1}]"] = float(coil.eddy.R_e[k]), float(coil.eddy.G_e[k])
    keys = ["i", "V_sens", "x", "psi", "f_m", "W_mag", "x_eddy"]
    inputs = {"V_th": V, "R_th": Z, "F_ex": lambda t: F if t >= 0.01 - 1e-12 else 0.0}
    tf, r = run(fmu_paths["coil"], 0.03, H, keys, params=p, inputs=inputs)
    col = ref.columns
    assert np.allclose(tf, ref.time, rtol=0, atol=1e-12)
    if F:
        assert col["x"].max() > 1e-2  # the armature flies off
    for k in keys:
        if np.max(np.abs(col[k])) > 1e-12 and np.ptp(col[k]) > 0.0:  # x held at 0; V_sens = V_th
            assert rel(r[k], col[k]) < 1e-6, (k, rel(r[k], col[k]))


def test_scenario_key_sets_the_fmu_parameter(tables, tmp_path):
    # selfsense run's parameters (cosim.fmu_system.lock_system): coil.cell_flux as the
    # code of the FMU spec, set in the scenario or taken from the calibration's [eddy]
    from cosim.fmu_system import lock_system
    from cosim.thesis_data import scenario

    cal = tmp_path / "cal.toml"
    cal.write_text('[eddy]\nR_e = [2e7]\nG_e = [3e3]\ncell_flux = "armature"\n')
    coil = {"model": "table", "table": str(tables["leak"]), "eddy": "calibration", "calibration": str(cal)}
    assert lock_system(scenario("t", coil=coil)).params["coil"]["cell_flux"] == 1
    assert lock_system(scenario("t", coil=dict(coil, cell_flux="coil"))).params["coil"]["cell_flux"] == 0
    assert (
        lock_system(scenario("t", coil={"model": "table", "table": str(LINEAR)})).params["coil"]["cell_flux"]
        == 0
    )
