"""``coil.eddy = "curve"``: the eddy-displacement x_eddy(t) replayed (thesis 5.44) in the
monolithic reference, against exact oracles, and its bad inputs."""

import numpy as np
import pytest

from cosim.reference import simulate
from cosim.thesis_data import scenario

X0 = 1e-5  # m
BASE = dict(
    detector={"method": "none"},
    load={"kind": "step", "F": 300.0, "t_start": 0.005},
)
INDUCTOR = {"activation": "inductor", "t_trigger": 0.012, "L_s": 2.0, "i_2": 0.5, "i_safe": 0.3}


def _csv(path, t, x):
    path.write_text("time,x_eddy\n" + "".join(f"{a:.17g},{b:.17g}\n" for a, b in zip(t, x)))
    return str(path)


def rel(a, b):
    """Max-norm error relative to the signal's size."""
    return float(np.max(np.abs(np.asarray(a) - b)) / np.max(np.abs(b)))


@pytest.mark.parametrize("circuit", [{}, INDUCTOR], ids=["standby", "inductor"])
def test_a_constant_curve_is_a_larger_residual_gap(tmp_path, circuit):
    # analytic law: R = (l + x0 + x + x_eddy)/(mu0 A_eq) with x_eddy constant is the law
    # with x0 + x_eddy, an exact oracle (the same ODE; only rounding differs). With the
    # inductor join at 12 ms the di/dt path and the junction take the curve too.
    xe = 2e-5
    curve = _csv(tmp_path / "c.csv", [0.0, 1.0], [xe, xe])
    run = {"stop_time": 0.02, "output_interval": 1e-4}
    a = simulate(scenario("a", run=run, coil={"x0": X0 + xe}, circuit=circuit, **BASE))
    b = simulate(
        scenario("b", run=run, coil={"x0": X0, "eddy": "curve", "eddy_curve": curve}, circuit=circuit, **BASE)
    )
    assert a.columns["x"].max() > 1e-3  # it flies off
    if circuit:
        assert a.summary["t_activate"] == pytest.approx(0.012)
    for k in ("i", "V_sens", "x", "psi", "f_m", "W_mag"):
        # 1e-9: rounding through the integrator's error control (measured 1e-15)
        assert rel(b.columns[k], a.columns[k]) < 1e-9, k
    assert np.all(b.columns["x_eddy"] == xe)
    assert b.summary["E_eddy"] == pytest.approx(0.0, abs=1e-15)  # a constant curve does no work


@pytest.mark.parametrize("circuit", [{}, INDUCTOR], ids=["standby", "inductor"])
def test_the_books_close_with_a_varying_curve(tmp_path, circuit):
    # x_eddy(t) imposed from outside: its work -int phi^2/(2 mu0 A_eq) dx_eddy is E_eddy,
    # 5.44's stored energy (R_m + x_eddy/(mu0 A_eq)) phi^2/2 is W_mag; the residual
    # supply - ohmic - eddy - dW_mag - mechanical - spark must vanish to the integrator's
    # tolerance (rtol 1e-10; bound 1e-8 of the supply energy)
    t = np.linspace(0.0, 0.02, 41)
    curve = _csv(tmp_path / "c.csv", t, 3e-5 * np.exp(-t / 4e-3) * np.cos(t / 3e-3))
    sc = scenario(
        "c",
        run={"stop_time": 0.02, "output_interval": 1e-4},
        coil={"x0": X0, "eddy": "curve", "eddy_curve": curve},
        circuit=circuit,
        **BASE,
    )
    s = simulate(sc).summary
    assert abs(s["E_eddy"]) > 1e-2 * s["E_supply"]  # the term is not negligible
    assert abs(s["energy_residual"]) < 1e-8 * s["E_supply"]


def test_the_curve_of_a_cell_run_replays_it(tmp_path):
    # the curve is where the cells' MMF was (x_eddy = mu0 A_eq sum theta_k / phi), so the
    # x_eddy(t) a cell run reports, replayed as a curve, reproduces the run up to the linear
    # interpolation of the curve: an error of order h^2. Oracle: that rate, from curves
    # sampled every 0.1 and 0.05 ms (the error ratio of a second-order method is 4;
    # measured 4.0; at 0.2 ms the 1 ms cell is not resolved yet, ratio 9).
    cal = tmp_path / "cal.toml"
    cal.write_text("[eddy]\nR_e = [3e6, 1e6]\nG_e = [3e3, 3e4]\n")
    run = {"stop_time": 0.01, "output_interval": 1e-4}
    coil = {"x0": X0, "eddy": "calibration", "calibration": str(cal)}
    cells = simulate(scenario("k", run=dict(run, output_interval=1.25e-5), coil=coil, **BASE))
    assert cells.columns["x"].max() > 1e-3  # it flies off
    errs = []
    for step in (8, 4):
        curve = _csv(tmp_path / f"c{step}.csv", cells.time[::step], cells.columns["x_eddy"][::step])
        rep = simulate(scenario("r", run=run, coil={"x0": X0, "eddy": "curve", "eddy_curve": curve}, **BASE))
        errs.append(rel(rep.columns["V_sens"], cells.columns["V_sens"][::8]))
    assert errs[1] < 1e-4  # the replay is the cell run (measured 5e-5 of the V_sens range)
    assert 3.0 < errs[0] / errs[1] < 5.0, errs  # second order in the sample spacing


@pytest.mark.parametrize(
    "text,allowed",
    [
        ("t,x_eddy\n0,0\n1,0\n", "'time' and 'x_eddy'"),
        ("time,x_eddy\n0,0\n0,1\n", "increasing time"),
        ("time,x_eddy\n0,0\n", "at least 2"),
        ("time,x_eddy\n0,0\n1,zero\n", "numbers in the time and x_eddy columns of data row 2"),
        ("time,x_eddy\n0,0\n1,nan\n", "finite"),
    ],
)
def test_a_bad_curve_exits_2_naming_file_key_value(cli, tmp_path, text, allowed):
    bad = tmp_path / "bad.csv"
    bad.write_text(text)
    sc = tmp_path / "s.toml"
    sc.write_text(f'[coil]\neddy = "curve"\neddy_curve = "{bad}"\n')
    code, _, err = cli("reference", sc, "--out", tmp_path / "out")
    line = err.strip()
    assert code == 2 and len(line.splitlines()) == 1, err
    assert str(sc) in line and "coil.eddy_curve" in line and str(bad) in line and allowed in line, line
    assert not (tmp_path / "out").exists()


def test_a_curve_key_is_required_with_eddy_curve(cli, tmp_path):
    sc = tmp_path / "s.toml"
    sc.write_text('[coil]\neddy = "curve"\n')
    code, _, err = cli("reference", sc)
    assert code == 2 and "coil.eddy_curve" in err and "missing" in err
