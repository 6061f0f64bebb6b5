"""The Riccati solvers compiled into arm_controller (fmus/arm/riccati.c) against scipy,
through a small C harness built with the same flags as the FMUs."""

import subprocess

import numpy as np
import pytest
from scipy.linalg import expm, solve_continuous_are, solve_discrete_are

from arm.controllers import ICMAR, TaskICMAR, _augment_continuous, _frozen_model
from arm.dynamics import PlanarArm
from fmus.build import CFLAGS, FMUS_DIR, compiler

pytestmark = pytest.mark.skipif(compiler() is None, reason="needs a C compiler")
HERE = __import__("pathlib").Path(__file__).parent


@pytest.fixture(scope="module")
def harness(tmp_path_factory):
    exe = tmp_path_factory.mktemp("ric") / "riccati_harness"
    subprocess.run(
        [
            compiler(),
            *CFLAGS,
            f"-I{FMUS_DIR / 'arm'}",
            str(HERE / "riccati_harness.c"),
            str(FMUS_DIR / "arm" / "riccati.c"),
            "-o",
            str(exe),
            "-lm",
        ],
        check=True,
    )
    return exe


def solve(exe, what, A, B, Q, R, G0=None):
    n, m = B.shape
    mats = [A, B, Q, R] + ([G0] if G0 is not None else [])
    text = f"{what} {n} {m}\n" + "\n".join(" ".join(repr(float(x)) for x in M.ravel()) for M in mats) + "\n"
    out = subprocess.run([str(exe)], input=text, capture_output=True, text=True, check=True).stdout.split(
        "\n"
    )
    status, iters = map(int, out[0].split())
    return status, iters, np.array(out[1].split(), dtype=float).reshape(n, n)


def rel(P, ref):
    return np.max(np.abs(P - ref)) / np.max(np.abs(ref))


def thesis_cases():
    """(A, B, Q, R) of the ICMAR update at t = 0 of Section 4.2 and of the task ICMAR of
    data/arm/future_task_icmar.toml, with the weights the controllers use."""
    arm = PlanarArm([0.3, 0.31, 0.1, 0.1], [1.75, 1.25, 0.3, 0.05], [0.01, 0.01, 2e-4, 2e-5])
    q0, qd = np.radians([80, 40, 50, 70]), np.zeros(4)
    c = ICMAR(arm, np.radians([100, 60, 70, 80]), [8, 7, 6, 5], [1, 0.9, 0.8, 0.7], [7, 6, 5, 4], 5.0, 5.0)
    out = []
    for t in (0.0, 0.5, 1.0):
        A, B = c.model(q0, qd + 0.3)
        Q, R = c.weights(t, q0)
        s = np.exp(-5.0 * t)
        out.append((A, B, Q * s, R * s))
    return out


def test_care_on_the_thesis_gains(harness):
    for A, B, Q, R in thesis_cases():
        st, it, P = solve(harness, "care", A, B, Q, R)
        assert st == 0
        ref = solve_continuous_are(A, B, Q, R)
        assert rel(P, ref) < 1e-9, rel(P, ref)
        # Newton-Kleinman from a perturbed stabilising gain (the FMU's route after the first update)
        G = np.linalg.solve(R, B.T @ ref) * 1.05
        st, it, P2 = solve(harness, "kleinman", A, B, Q, R, G)
        assert st == 0 and rel(P2, ref) < 1e-9, rel(P2, ref)


def _random_stabilisable(rng, n, m):
    A = rng.normal(size=(n, n))
    B = rng.normal(size=(n, m))
    L = rng.normal(size=(n, n))
    Q = L @ L.T / n + 0.1 * np.eye(n)
    M = rng.normal(size=(m, m))
    R = M @ M.T / m + 0.5 * np.eye(m)
    return A, B, Q, R


@pytest.mark.parametrize("seed", range(20))
def test_care_and_dare_on_random_cases(harness, seed):
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(2, 13)), 0
    m = int(rng.integers(1, n + 1))
    A, B, Q, R = _random_stabilisable(rng, n, m)
    st, _, P = solve(harness, "care", A, B, Q, R)
    ref = solve_continuous_are(A, B, Q, R)
    assert st == 0 and rel(P, ref) < 1e-9, rel(P, ref)
    Ad = expm(0.1 * A)
    Bd = 0.1 * B
    st, _, P = solve(harness, "dare", Ad, Bd, Q, R)
    ref = solve_discrete_are(Ad, Bd, Q, R)
    assert st == 0 and rel(P, ref) < 1e-9, rel(P, ref)


def test_dare_on_the_idmar_model(harness):
    arm = PlanarArm([0.3, 0.31, 0.1, 0.1], [1.75, 1.25, 0.3, 0.05], [0.01, 0.01, 2e-4, 2e-5])
    q, qd, h = np.radians([80, 40, 50, 70]), np.full(4, 0.2), 0.01
    A2, B2 = _frozen_model(arm, q, qd, np.diag([1, 0.9, 0.8, 0.7]), np.eye(4))
    E = np.zeros((12, 12))
    E[:8, :8], E[:8, 8:] = A2, B2
    Phi = expm(E * h)
    Ad, Bd = Phi[:8, :8], Phi[:8, 8:]
    Az = np.block([[Ad, Bd], [np.zeros((4, 8)), np.eye(4)]])
    Bz = np.vstack([Bd, np.eye(4)])
    Q = np.zeros((12, 12))
    Q[:4, :4] = np.diag([8, 7, 6, 5]) * h
    R = np.diag([7, 6, 5, 4]) * np.exp(5 * np.diag(q - np.radians([100, 60, 70, 80]))) / h
    st, _, P = solve(harness, "dare", Az, Bz, Q, R)
    ref = solve_discrete_are(Az, Bz, Q, R)
    assert st == 0 and rel(P, ref) < 1e-9, rel(P, ref)


def test_no_stabilising_solution_is_reported(harness):
    # an unstable mode that the input cannot reach: no stabilising solution
    A = np.diag([1.0, -1.0])
    B = np.array([[0.0], [1.0]])
    Q, R = np.eye(2), np.eye(1)
    st, _, _ = solve(harness, "care", A, B, Q, R)
    assert st < 0
    st, _, _ = solve(harness, "dare", np.diag([1.5, 0.5]), B, Q, R)
    assert st < 0
    # a Kleinman start that does not stabilise is refused, then the sign method solves it
    A = np.array([[0.0, 1.0], [2.0, -1.0]])
    B = np.array([[0.0], [1.0]])
    st, _, P = solve(harness, "kleinman", A, B, Q, R, np.zeros((1, 2)))
    assert st == 0 and rel(P, solve_continuous_are(A, B, Q, R)) < 1e-9


def test_task_icmar_model(harness):
    arm = PlanarArm([0.3, 0.31, 0.1], [1.75, 1.25, 0.3], [0.01, 0.01, 2e-4], passive=(0,), friction=(0.3,))
    c = TaskICMAR(arm, [0.0, 0.46], [7, 6], [0.9, 0.8], [0.05, 0.05], 5.0, 5.0)
    q = np.radians([30, 40, 50])
    Jn = c._frame(q) @ arm.jacobian(q)[:, [1, 2]]
    Qq = Jn.T @ np.diag([7, 6]) @ Jn
    Qq += 1e-3 * np.trace(Qq) * np.eye(2)
    H = arm.mass_matrix(q)[1:, 1:]
    A2 = np.zeros((4, 4))
    A2[:2, 2:] = np.eye(2)
    A2[2:, 2:] = -np.linalg.solve(H, np.diag([0.9, 0.8]))
    A, B = _augment_continuous(A2, np.vstack([np.zeros((2, 2)), np.linalg.inv(H)]))
    Q = np.zeros((6, 6))
    Q[:2, :2] = Qq
    R = np.diag([0.05, 0.05])
    st, _, P = solve(harness, "care", A, B, Q, R)
    ref = solve_continuous_are(A, B, Q, R)
    assert st == 0 and rel(P, ref) < 1e-9, rel(P, ref)
