"""The load FMU: step, pulse, table, UL 1034 ram on a Hertz buffer."""

import numpy as np
import pytest
from fmu_master import FMICallException, Slave, run
from scipy.integrate import quad

G = 9.80665
OUT = ["F_ex", "delta", "ddelta", "F_buffer", "E_ram"]


def test_step_and_pulse(fmu_paths):
    t, r = run(fmu_paths["load"], 0.03, 1e-4, OUT, params=dict(kind=0, F=16.0, t_start=0.01))
    assert np.array_equal(r["F_ex"], np.where(t >= 0.01 - 1e-12, 16.0, 0.0))
    t, r = run(
        fmu_paths["load"], 0.03, 1e-4, OUT, params=dict(kind=1, F_peak=1400.0, t_start=0.005, duration=0.01)
    )
    s = t - 0.005
    ex = np.where((s >= -1e-12) & (s <= 0.01), 1400.0 * np.sin(np.pi * s / 0.01) ** 2, 0.0)
    assert np.allclose(r["F_ex"], ex, rtol=0, atol=1e-9)


TABLE = "time,F_ex\n0.0,0.0\n0.01,0.0\n0.02,50.0\n0.05,50.0\n0.06,0.0\n"


@pytest.mark.parametrize("how", ["string", "resource", "absolute"])
def test_table(fmu_paths, tmp_path, how):
    if how == "string":
        params = dict(kind=2, table=TABLE.replace("\n", ";"))
    elif how == "resource":
        params = dict(kind=2, file="example_table.csv")  # shipped in resources/ of the FMU
    else:
        p = tmp_path / "t.csv"
        p.write_text(TABLE)
        params = dict(kind=2, file=str(p))
    t, r = run(fmu_paths["load"], 0.08, 1e-3, OUT, params=params)
    ex = np.interp(t, [0, 0.01, 0.02, 0.05, 0.06], [0, 0, 50, 50, 0])
    assert np.allclose(r["F_ex"], ex, rtol=0, atol=1e-9)


@pytest.mark.parametrize(
    "bad, msg",
    [
        ("time,F_ex\n0,1\n0,2", "greater than"),
        ("0,1\nabc", "not 'time,F_ex'"),
        ("", "needs the parameter table or file"),
    ],
)
def test_bad_table_is_an_error(fmu_paths, bad, msg):
    with pytest.raises(FMICallException):
        Slave(fmu_paths["load"], params=dict(kind=2, table=bad))


def test_ul1034_ram_conserves_energy_and_matches_hertz(fmu_paths):
    # buffer_c = 0: elastic Hertz impact. E = M g h with h = L - sqrt(L^2 - d^2);
    # delta_max = ((n + 1) E / k)^(1/(n+1)); contact time = 2 delta_max / v0 *
    # int_0^1 (1 - u^(n+1))^(-1/2) du (2.943 delta_max / v0 for n = 1.5).
    M, L, d, k, n = 45.4, 1.8, 0.889, 2.0e6, 1.5
    params = dict(
        kind=3,
        t_start=0.002,
        pullback=d,
        ram_mass=M,
        cable_length=L,
        buffer_k=k,
        buffer_n=n,
        buffer_c=0.0,
        transfer=0.15,
    )
    t, r = run(fmu_paths["load"], 0.05, 1e-5, OUT, params=params)
    E = M * G * (L - np.sqrt(L**2 - d**2))
    v0 = np.sqrt(2 * E / M)
    on = r["delta"] > 0
    assert np.allclose(r["E_ram"][on], E, rtol=1e-8)
    dmax = ((n + 1) * E / k) ** (1 / (n + 1))
    assert r["delta"].max() == pytest.approx(dmax, rel=1e-4)  # sampled at 1e-5 s near the flat top
    T = 2 * dmax / v0 * quad(lambda u: (1 - u ** (n + 1)) ** -0.5, 0, 1)[0]
    assert t[on][-1] - t[on][0] == pytest.approx(T, abs=2e-5)  # two samples of 1e-5 s
    assert r["ddelta"][-1] == pytest.approx(-v0, rel=1e-8)  # leaves with the arrival speed
    assert np.allclose(r["F_ex"], 0.15 * r["F_buffer"], rtol=1e-15)
    assert r["F_buffer"].max() == pytest.approx(k * dmax**n, rel=2e-4)


def test_ul1034_damping_dissipates(fmu_paths):
    params = dict(kind=3, t_start=0.0, buffer_c=2.0)
    t, r = run(fmu_paths["load"], 0.03, 1e-4, OUT, params=params)
    assert np.all(np.diff(r["E_ram"][1:]) <= 1e-9) and r["E_ram"][-1] < 0.9 * r["E_ram"][0]


@pytest.mark.parametrize(
    "params",
    [dict(kind=1, F_peak=1000.0, t_start=0.0, duration=0.02), dict(kind=3, t_start=0.0, buffer_c=0.5)],
)
def test_output_derivatives_match_finite_differences(fmu_paths, params):
    # central differences of F_ex over +-h at h = 1e-5 s: O(h^2) error, 1e-4 relative
    h = 1e-5
    s = Slave(fmu_paths["load"], params=params)
    F, d1, d2 = [], [], []
    vr = s.vars["F_ex"].valueReference
    for _ in range(800):
        s.step(h)
        F.append(s.get("F_ex")[0])
        d1.append(s.fmu.getRealOutputDerivatives([vr], [1])[0])
        d2.append(s.fmu.getRealOutputDerivatives([vr], [2])[0])
    s.free()
    F, d1, d2 = map(np.array, (F, d1, d2))
    fd1 = (F[2:] - F[:-2]) / (2 * h)
    fd2 = (F[2:] - 2 * F[1:-1] + F[:-2]) / h**2
    sl = slice(100, 600)  # away from the start of the impact, where d2F is singular (n = 1.5)
    assert np.max(np.abs(d1[1:-1][sl] - fd1[sl])) < 1e-4 * np.max(np.abs(fd1[sl]))
    assert np.max(np.abs(d2[1:-1][sl] - fd2[sl])) < 1e-3 * np.max(np.abs(fd2[sl]))


def test_pullback_beyond_cable_is_an_error(fmu_paths):
    with pytest.raises(FMICallException):
        Slave(fmu_paths["load"], params=dict(kind=3, pullback=2.0, cable_length=1.8))
