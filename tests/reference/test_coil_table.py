"""The table coil law (cosim.lumped.coil_table) and the reference running on it."""

from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import CubicSpline, PchipInterpolator

from cosim.errors import InputError
from cosim.fmu_system import lock_system
from cosim.lumped.coil_table import TableLaw, load_table_law, pchip_slopes, spline_operator
from cosim.lumped.constants import MU0
from cosim.reference import simulate
from cosim.thesis_data import scenario
from fem.tables import graded_currents, graded_openings, read_tables

ROOT = Path(__file__).resolve().parents[2]
BH, LIN = ROOT / "data/fem/tables_bh.csv", ROOT / "data/fem/tables_linear.csv"
#: cells on the coil flux (the shipped fem_solid.toml puts its cells on the armature flux,
#: which the analytic law and a table without psi_a cannot take)
CELLS = str(ROOT / "data/calibration/fem_solid_coilflux.toml")
N, A_EQ, L_CORE, X0 = 870.0, 0.0016, 6.11e-5, 12.6e-6


@pytest.fixture(scope="module")
def bh():
    return load_table_law(BH)


def test_slopes_and_spline_are_scipys(bh):
    # two independent implementations: scipy's PchipInterpolator and CubicSpline
    for j in range(bh.x.size):
        d = PchipInterpolator(bh.i, bh.p[j]).derivative()(bh.i)
        assert pchip_slopes(bh.i, bh.p[j]) == pytest.approx(d, rel=1e-12, abs=1e-15)
    y = np.random.default_rng(0).normal(size=bh.u.size)
    assert spline_operator(bh.u) @ y == pytest.approx(CubicSpline(bh.u, y)(bh.u, 2), abs=1e-10)
    xs = np.concatenate([[0.0], np.geomspace(1e-7, 9.9e-3, 23)])
    for i in (0.003, 0.05, 0.4, 1.7):
        rows = [PchipInterpolator(bh.i, bh.p[j])(i) for j in range(bh.x.size)]
        ref = CubicSpline(bh.u, rows)(np.log(xs + bh.x_ref))
        assert [bh.psi(x, i) for x in xs] == pytest.approx(ref, rel=1e-12)


@pytest.mark.parametrize("x", [0.0, 3e-5, 4e-4, 6e-3, 1.2e-2])
@pytest.mark.parametrize("i", [0.01, 0.12, 0.9, 1.9])
def test_one_energy_function(bh, x, i):
    # psi = dW'/di and f_m = -dW'/dx (central differences, step 1e-6 relative: error ~1e-10
    # from truncation and rounding, bound 1e-7), i(psi(x, i), x) = i, W = psi i - W'
    h, hx = 1e-6 * i, 1e-6 * (x + bh.x_ref)
    assert bh.psi(x, i) == pytest.approx((bh.coenergy(x, i + h) - bh.coenergy(x, i - h)) / (2 * h), rel=1e-7)
    W = lambda xx: bh.coenergy(xx, i)  # noqa: E731
    # at contact, one-sided (the law continues linearly in u below x = 0: C1, not C2)
    f_fd = -(
        (W(x + hx) - W(x - hx)) / (2 * hx)
        if x > 0
        else (-3 * W(x) + 4 * W(x + hx) - W(x + 2 * hx)) / (2 * hx)
    )
    assert bh.force(x, i) == pytest.approx(f_fd, rel=1e-7)
    dpsi_di, dpsi_dx = bh.derivatives(x, i)
    assert dpsi_di == pytest.approx((bh.psi(x, i + h) - bh.psi(x, i - h)) / (2 * h), rel=1e-6)
    P = lambda xx: bh.psi(xx, i)  # noqa: E731
    dp_fd = (
        (P(x + hx) - P(x - hx)) / (2 * hx)
        if x > 0
        else (-3 * P(x) + 4 * P(x + hx) - P(x + 2 * hx)) / (2 * hx)
    )
    assert dpsi_dx == pytest.approx(dp_fd, rel=1e-6)
    p = bh.psi(x, i)
    assert bh.current(x, p) == pytest.approx(i, rel=1e-13)
    assert bh.current(x, -p) == pytest.approx(-i, rel=1e-13) and bh.psi(x, -i) == -p
    assert bh.energy(x, p) == pytest.approx(p * i - bh.coenergy(x, i), rel=1e-13)


def test_monotone_and_c1_across_the_knots(bh):
    # physics: differential inductance > 0 everywhere (also beyond the table's ends)
    xs = np.concatenate([[0.0], np.geomspace(1e-7, 1.5e-2, 60)])
    cur = np.linspace(0, 2.2, 89)[1:]
    assert min(bh.derivatives(x, i)[0] for x in xs for i in cur) > 0
    # C1: psi, dpsi/di and the force are continuous across the current and opening knots
    e = 1e-9
    for i in bh.i[1:-1]:
        for x in (0.0, 2e-4, 5e-3):
            lo, hi = bh.derivatives(x, i * (1 - e)), bh.derivatives(x, i * (1 + e))
            assert lo[0] == pytest.approx(hi[0], rel=1e-6)
    for x in bh.x[1:]:
        for i in (0.02, 0.3, 1.5):
            xl, xh = x - e * (x + bh.x_ref), x + e * (x + bh.x_ref)
            assert bh.force(xl, i) == pytest.approx(bh.force(xh, i), rel=1e-6)
            assert bh.derivatives(xl, i)[1] == pytest.approx(bh.derivatives(xh, i)[1], rel=1e-6)


@pytest.mark.parametrize("path, worst, typical", [(LIN, 0.01, 0.001), (BH, 0.06, 0.005)])
def test_law_force_against_the_fem_stress_force(path, worst, typical):
    # the force of the law (-dW'/dx of the interpolated psi) at the table's own points
    # against the eggshell force of each FEM solve. Measured: linear 0.47 % max; B-H
    # 5.2 % at contact and the first current step (4.6 mA, where the initial B-H curve
    # bends psi(i) most), <= 2.8 % beyond, median 0.15 %.
    law, tab = load_table_law(path), read_tables(path)
    F = np.array([[law.force(x, i) for i in tab.i[1:]] for x in tab.x])
    rel = np.abs(F / tab.f_m[:, 1:] - 1)
    assert rel.max() < worst and np.median(rel) < typical


def _analytic_table(tmp_path):
    x, cur = graded_openings(1e-2), graded_currents(2.0)
    L = MU0 * N**2 * A_EQ / (L_CORE + X0 + x)
    path = tmp_path / "analytic.csv"
    rows = [
        [xj, i, Lj * i, 0.5 * Lj * i * i, 0.5 * Lj * i * i / (L_CORE + X0 + xj), 0]
        for xj, Lj in zip(x, L)
        for i in cur
    ]
    np.savetxt(
        path, rows, delimiter=",", header="x,i,psi,W_co,f_m,newton_iterations", comments="", fmt="%.17g"
    )
    return path


def _sc(coil, **circ):
    return scenario(
        "t",
        run={"stop_time": 0.03, "output_interval": 1e-4, "seed": 3},
        coil=dict({"x0": X0, "eddy": "calibration", "calibration": CELLS}, **coil),
        circuit=dict(
            {
                "V_sup": 12.0,
                "Z_x": 500.0,
                "V_up": 95.0,
                "i_safe": 0.18,
                "activation": "direct",
                "t_trigger": 0.013,
            },
            **circ,
        ),
        detector={
            "method": "threshold",
            "threshold": 0.12,
            "noise_sigma": 0.0,
            "theta0": 1.18,
            "sigma": 0.01,
        },
        load={"kind": "step", "F": 75.0, "t_start": 0.01},
    )


@pytest.mark.parametrize("activation, x_far", [("direct", 5e-5), ("none", 3e-3)])
def test_table_of_the_analytic_law_reproduces_the_analytic_coil(tmp_path, activation, x_far):
    # end-to-end oracle: a table sampled from psi = N^2 mu0 A_eq i / (l + x0 + x) on the
    # shipped grid must give the analytic reference's run (75 N pull, recovered by 95 V at
    # 13 ms, or not). Bound 5e-3 of each signal's range: on that grid the spline in
    # ln(x + x0) gives 1/(l + x0 + x) to 3.2e-4 and its derivative (the force) to 0.74 %
    # (measured, worst between 50 and 75 um); the runs differ by <= 1.3e-3 (measured).
    ana = simulate(_sc({}, activation=activation))
    tab = simulate(_sc({"model": "table", "table": str(_analytic_table(tmp_path))}, activation=activation))
    assert ana.summary["x_max"] > x_far  # the armature moves
    for k in ("i", "V_sens", "x", "f_m", "psi"):
        a, b = ana.columns[k], tab.columns[k]
        # x near balance (75 N against 65 N of hold) feels the force error 5x: 1e-2
        assert np.max(np.abs(a - b)) < (1e-2 if k == "x" else 5e-3) * np.ptp(a), k
    assert tab.summary["t_activate"] == ana.summary["t_activate"]


@pytest.mark.parametrize("activation", ["direct", "capacitor", "inductor"])
def test_energy_books_of_the_table_coil_close(activation):
    # B-H table, eddy cells, the armature pulled off by 300 N, activation at 13 ms:
    # supply = ohmic + eddy + magnetic + mechanical (+ capacitor, inductor, spark) to
    # 1e-6 of E_supply (the required bound; the integrator runs at rtol 1e-10)
    sc = _sc({"model": "table", "table": str(BH)}, activation=activation)
    sc["load"]["F"] = 300.0
    res = simulate(sc)
    s = res.summary
    assert s["x_max"] > 1e-4 and s["t_activate"] is not None and s["E_eddy"] > 0
    assert abs(s["energy_residual"]) < 1e-6 * s["E_supply"]


def test_scenario_errors(tmp_path):
    with pytest.raises(InputError, match="coil.table"):
        scenario("t", coil={"model": "table"})
    bad = tmp_path / "bad.csv"
    bad.write_text("x,i,psi\n0,0,0\n0,1,1\n1e-3,0,0\n1e-3,1,0.5\n1e-2,0,0\n")
    with pytest.raises(InputError, match="coil.table"):
        scenario("t", coil={"model": "table", "table": str(bad)})
    # the co-simulation hands the coil FMU the same table (absolute path) and x_ref
    p = lock_system(scenario("t", coil={"model": "table", "table": str(BH)})).params["coil"]
    assert Path(p["table_file"]) == BH.resolve() and p["table_x_ref"] == pytest.approx(12.6e-6)


def test_law_rejects_non_monotone_tables():
    with pytest.raises(ValueError, match="increase"):
        TableLaw([0.0, 1e-3], [0.0, 1.0, 2.0], [[0, 1, 0.5], [0, 0.5, 1]], 1e-5)
