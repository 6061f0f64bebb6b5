"""The detector FMU: C noise = the shared vectors, learning, GLR (5.55), threshold, ADC."""

import csv
import ctypes
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fmu_master import Slave, run

from cosim.lumped.noise import normal
from fmus.build import RUNTIME_DIR, compiler

VECTORS = Path(__file__).parents[1] / "data" / "noise_vectors.csv"
OUT = ["y", "g", "alarm", "t_alarm", "theta0_used", "sigma_used", "samples", "learning"]


def rows():
    with open(VECTORS) as fh:
        return [(int(r["seed"]), int(r["k"]), float(r["n"])) for r in csv.DictReader(fh)]


@pytest.fixture(scope="module")
def c_noise(tmp_path_factory):
    """noise.c alone as a shared library (the FMUs hide its symbols)."""
    so = tmp_path_factory.mktemp("noise") / "libnoise.so"
    subprocess.run(
        [
            compiler(),
            "-std=c99",
            "-O2",
            "-ffp-contract=off",
            "-fPIC",
            "-shared",
            str(RUNTIME_DIR / "noise.c"),
            "-o",
            str(so),
            "-lm",
        ],
        check=True,
    )
    lib = ctypes.CDLL(str(so))
    lib.noise_normal.restype = ctypes.c_double
    lib.noise_normal.argtypes = [ctypes.c_uint64, ctypes.c_uint64]
    return lib


def test_c_noise_reproduces_shared_vectors(c_noise):
    for seed, k, n in rows():
        assert c_noise.noise_normal(seed, k) == n, (seed, k)  # bit-identical, not approximately


def test_fmu_samples_are_the_shared_vectors(fmu_paths):
    # method none, V_sens = 0, noise_sigma = 1: y_k = n(seed, k). T_s = 1 s so that the
    # start time k selects sample k exactly.
    from fmus.parameters import split_seed

    for seed, k, n in rows():
        lo, hi = split_seed(seed)  # 64-bit seed as two FMI Integers
        s = Slave(
            fmu_paths["detector"],
            params=dict(method=0, T_s=1.0, noise_sigma=1.0, seed=lo, seed_high=hi),
            start=float(k),
        )
        s.step(1.0)
        assert s.get("y")[0] == n
        s.free()


def glr_numpy(y, theta0, sigma, M):
    g = np.zeros(len(y))
    for k in range(len(y)):
        best = 0.0
        for j in range(max(0, k - M + 1), k + 1):
            n = k - j + 1
            best = max(best, n / 2 * (y[j : k + 1].mean() - theta0) ** 2 / sigma**2)
        g[k] = best
    return g


def test_glr_with_learning_matches_numpy(fmu_paths):
    T, n_learn, M, h, sig, seed = 1e-3, 50, 20, 10.0, 0.05, 7
    V = lambda t: 2.8 if t < 0.1 - 1e-12 else 2.75  # noqa: E731
    params = dict(method=1, T_s=T, M=M, h=h, noise_sigma=sig, seed=seed, n_learn=n_learn, learn_sigma=True)
    t, r = run(fmu_paths["detector"], 0.2, T, OUT, params=params, inputs=dict(V_sens=V))
    y = np.array([V(kk * T) + sig * normal(seed, kk) for kk in range(200)])  # Python ints: see report
    assert np.array_equal(r["y"][1:], y)
    th, sd = y[:n_learn].mean(), y[:n_learn].std(ddof=1)
    assert r["theta0_used"][-1] == pytest.approx(th, rel=1e-14)
    assert r["sigma_used"][-1] == pytest.approx(sd, rel=1e-12)
    g = glr_numpy(y[n_learn:], th, sd, M)
    # outputs at t = (k+1) T hold the decision of sample k; 1e-9: summation order differs
    assert np.allclose(r["g"][1 + n_learn :], g, rtol=1e-9, atol=1e-12)
    assert np.all(r["g"][1 : 1 + n_learn] == 0) and np.all(r["learning"][1:n_learn])
    k_alarm = n_learn + int(np.argmax(g >= h))
    assert g.max() >= h
    assert r["t_alarm"][-1] == pytest.approx(k_alarm * T, abs=1e-15)
    assert np.all(r["alarm"][t > k_alarm * T + 1e-9]) and not np.any(r["alarm"][t <= k_alarm * T + 1e-9])


def test_threshold_and_adc_quantisation(fmu_paths):
    T, lsb, sig = 1e-3, 0.01, 0.004
    V = lambda t: 2.8 - 2.0 * max(0.0, t - 0.02)  # noqa: E731
    params = dict(
        method=2,
        T_s=T,
        theta0=2.8,
        learn_theta0=False,
        learn_sigma=False,
        threshold=0.12,
        noise_sigma=sig,
        seed=3,
        adc_lsb=lsb,
    )
    t, r = run(fmu_paths["detector"], 0.15, T, OUT, params=params, inputs=dict(V_sens=V))
    y = np.array([lsb * np.round((V(k * T) + sig * normal(3, k)) / lsb) for k in range(150)])
    assert np.array_equal(r["y"][1:], y)
    k_alarm = int(np.argmax(2.8 - y >= 0.12))
    assert r["t_alarm"][-1] == pytest.approx(k_alarm * T, abs=1e-15)


@pytest.mark.parametrize("ratio", [0.25, 2.0])
def test_sampling_grid_independent_of_the_step(fmu_paths, ratio):
    # samples stay at t_k = k T_s: with h = T_s/4 one sample every 4 steps, with h = 2 T_s
    # two per step (the input is held over the step)
    T = 1e-3
    t, r = run(
        fmu_paths["detector"],
        0.02,
        ratio * T,
        OUT,
        params=dict(method=0, T_s=T, noise_sigma=1.0, seed=5),
        inputs=dict(V_sens=0.0),
    )
    assert r["samples"][-1] == 20
    assert r["y"][-1] == normal(5, 19)


def test_learned_sigma_zero_is_an_error(fmu_paths):
    s = Slave(fmu_paths["detector"], params=dict(method=1, n_learn=5, noise_sigma=0.0, learn_sigma=True))
    from fmu_master import FMICallException

    with pytest.raises(FMICallException):
        for _ in range(10):
            s.step(1e-3)
    assert any("learned sigma" in m for _, _, m in s.messages)
    s.fmu.freeInstance()
