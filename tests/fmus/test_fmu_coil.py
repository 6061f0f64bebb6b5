"""The coil FMU against analytic solutions and independent scipy integrations of the
equations of docs/lumped-model.md (written again here, not taken from the C code)."""

import numpy as np
import pytest
from fmu_master import run
from scipy.integrate import solve_ivp
from scipy.linalg import expm

MU0 = 4e-7 * np.pi
P = dict(N=870.0, A_eq=0.0016, l=6.11e-5, R_c=54.5, m=1.6)
OUT = ["i", "V_sens", "x", "v", "phi", "f_m", "q", "W_mag", "E_eddy", "x_eddy", "contact", "E_join"]


def rel(a, b):
    return np.max(np.abs(np.asarray(a) - b)) / np.max(np.abs(b))


def test_rl_step_response_armature_held(fmu_paths):
    # i(t) = V/R (1 - exp(-R t / L)), L = mu0 N^2 A / l; the solver runs at rtol 1e-9,
    # so 1e-7 relative leaves two orders of margin.
    t, r = run(
        fmu_paths["coil"], 0.2, 1e-3, OUT, params=dict(P, initial=1), inputs=dict(V_th=12.0, R_th=500.0)
    )
    L = MU0 * P["N"] ** 2 * P["A_eq"] / P["l"]
    R = 554.5
    assert rel(r["i"], 12 / R * (1 - np.exp(-R * t / L))) < 1e-7
    # V_sens = V_th - R_th i (Thevenin drive)
    assert rel(r["V_sens"], 12.0 - 500.0 * r["i"]) < 1e-9
    assert np.all(r["x"] == 0.0) and np.all(r["contact"])


def test_eddy_cells_held_match_matrix_exponential(fmu_paths):
    # Armature held: the flux states obey a linear ODE y' = A y + b, solved exactly by expm.
    Re, Ge = np.array([2e7, 5e7]), np.array([3e3, 1e4])
    N, Aeq, l, Rc = P["N"], P["A_eq"], P["l"], P["R_c"]
    Rm, R, V = l / (MU0 * Aeq), 500.0 + Rc, 12.0
    # N i = Rm phi + sum Re (phi - phi_k); N phi' = V - R i; phi_k' = Re (phi - phi_k) / Ge
    n = 3
    A = np.zeros((n + 1, n + 1))
    A[0, 0] = -R * (Rm + Re.sum()) / N**2
    A[0, 1:3] = R * Re / N**2
    for k in range(2):
        A[1 + k, 0] = Re[k] / Ge[k]
        A[1 + k, 1 + k] = -Re[k] / Ge[k]
    A[0, 3] = V / N  # constant input as an augmented state equal to 1
    y0 = np.array([0.0, 0.0, 0.0, 1.0])
    params = dict(P, initial=1, n_e=2, **{"R_e[1]": Re[0], "R_e[2]": Re[1], "G_e[1]": Ge[0], "G_e[2]": Ge[1]})
    t, r = run(fmu_paths["coil"], 0.05, 5e-4, OUT, params=params, inputs=dict(V_th=V, R_th=500.0))
    ys = np.array([expm(A * tk) @ y0 for tk in t])
    i_ex = (Rm * ys[:, 0] + Re[0] * (ys[:, 0] - ys[:, 1]) + Re[1] * (ys[:, 0] - ys[:, 2])) / N
    assert rel(r["phi"], ys[:, 0]) < 1e-7
    # i = ((R_m + sum R_e) phi - sum R_e phi_k) / N cancels: sum R_e / R_m ~ 2300 amplifies
    # the solver's 1e-9 relative flux error, hence 1e-5 here
    assert rel(r["i"], i_ex) < 1e-5
    # the eddy MMF delays the flux: x_eddy > 0 while the flux rises
    assert r["x_eddy"][5] > 0


def test_free_flight_without_current(fmu_paths):
    # no drive, F_ex = 50 N from x = 0: x = F t^2 / (2 m)
    t, r = run(
        fmu_paths["coil"], 0.02, 1e-3, OUT, params=dict(P, initial=1), inputs=dict(V_th=0.0, F_ex=50.0)
    )
    assert rel(r["x"], 50.0 * t**2 / (2 * P["m"])) < 1e-9
    assert not r["contact"][-1]


def _oracle(params, Re, Ge, F_of_t, t_grid, V=12.0, R_th=500.0):
    """Independent integration: free flight with impact, contact with release."""
    N, Aeq, l, x0, Rc, m = (params[k] for k in ("N", "A_eq", "l", "x0", "R_c", "m"))
    ne = len(Re)

    def cur(y):
        Rm = (l + x0 + y[ne + 1]) / (MU0 * Aeq)
        th = Re * (y[0] - y[1 : ne + 1])
        return (Rm * y[0] + th.sum()) / N, th

    def rhs(t, y, contact):
        i, th = cur(y)
        dy = np.zeros_like(y)
        dy[0] = (V - (R_th + Rc) * i) / N
        dy[1 : ne + 1] = th / Ge
        if not contact:
            dy[ne + 1] = y[ne + 2]
            dy[ne + 2] = (F_of_t(t) - y[0] ** 2 / (2 * MU0 * Aeq)) / m
        return dy

    i0 = V / (R_th + Rc)
    phi0 = N * i0 / ((l + x0) / (MU0 * Aeq))
    y = np.array([phi0] * (ne + 1) + [0.0, 0.0])
    contact = F_of_t(0.0) <= y[0] ** 2 / (2 * MU0 * Aeq)
    out = np.empty((len(t_grid), len(y)))
    t0, j = 0.0, 0
    out[0] = y
    j = 1
    while j < len(t_grid):

        def impact(t, y, c=None):
            return y[ne + 1] + 0.0

        impact.terminal, impact.direction = True, -1

        def release(t, y, c=None):
            return F_of_t(t) - y[0] ** 2 / (2 * MU0 * Aeq)

        release.terminal, release.direction = True, 1
        ev = [release] if contact else [impact]
        tb = [tk for tk in t_grid[j:]]
        sol = solve_ivp(
            rhs,
            (t0, t_grid[-1]),
            y,
            args=(contact,),
            method="DOP853",
            rtol=1e-11,
            atol=1e-14,
            events=ev,
            t_eval=tb,
            dense_output=False,
        )
        nn = len(sol.t)
        out[j : j + nn] = sol.y.T
        j += nn
        if sol.status == 1:
            t0, y = sol.t_events[0][0], sol.y_events[0][0].copy()
            if contact:
                contact = False
            else:
                y[ne + 1] = 0.0
                y[ne + 2] = 0.0
                contact = F_of_t(t0) <= y[0] ** 2 / (2 * MU0 * Aeq)
        else:
            break
    i = np.array([cur(yy)[0] for yy in out])
    return out, i


@pytest.mark.parametrize("n_e", [0, 2])
def test_release_flight_and_impact_match_scipy(fmu_paths, n_e):
    # 120 N pulls the armature off (stand-by holding force 95 N), drops to 0 at 3 ms: the
    # armature flies out, is pulled back and hits the pole face (inelastic), then stays.
    # The load switches on the communication grid (h = 1e-4), so no coupling error enters.
    Re, Ge = np.array([2e7, 5e7])[:n_e], np.array([3e3, 1e4])[:n_e]
    params = dict(
        P,
        n_e=n_e,
        **{f"R_e[{k + 1}]": Re[k] for k in range(n_e)},
        **{f"G_e[{k + 1}]": Ge[k] for k in range(n_e)},
    )
    F = lambda t: 120.0 if t < 3e-3 - 1e-12 else 0.0  # noqa: E731
    t, r = run(fmu_paths["coil"], 0.02, 1e-4, OUT, params=params, inputs=dict(V_th=12.0, R_th=500.0, F_ex=F))
    ys, i = _oracle(P | {"x0": 0.0}, Re, Ge, F, t)
    assert r["x"].max() > 1e-5, "the armature must separate"
    assert r["contact"][-1] and 0 < t[np.argmax(r["x"])] < 0.02
    # tolerance: both integrators at rtol <= 1e-9; the impact time is located to ~1e-13 s
    assert rel(r["x"], ys[:, n_e + 1]) < 1e-6
    # with eddy cells i cancels (sum R_e / R_m ~ 2300, see above): 1e-5
    assert rel(r["i"], i) < (1e-6 if n_e == 0 else 1e-5)
    assert rel(r["phi"], ys[:, 0]) < 1e-6


def test_energy_balance_with_eddy_and_motion(fmu_paths):
    # integral of N i dphi/dt = dW_mag + E_eddy + dKE - F_ex dx (F_ex constant)
    Re, Ge = [2e7, 5e7], [3e3, 1e4]
    params = dict(P, n_e=2, **{"R_e[1]": Re[0], "R_e[2]": Re[1], "G_e[1]": Ge[0], "G_e[2]": Ge[1]})
    t, r = run(
        fmu_paths["coil"], 0.01, 1e-5, OUT, params=params, inputs=dict(V_th=12.0, R_th=500.0, F_ex=120.0)
    )
    p_in = r["i"] * (r["V_sens"] - P["R_c"] * r["i"])
    E_in = np.trapz(p_in, t) if hasattr(np, "trapz") else np.trapezoid(p_in, t)
    dKE = 0.5 * P["m"] * r["v"][-1] ** 2
    rhs = r["W_mag"][-1] - r["W_mag"][0] + r["E_eddy"][-1] + dKE - 120.0 * r["x"][-1]
    # trapezoid rule at 1e-5 s on a 10 ms transient: error well below 1e-4 of the terms
    assert abs(E_in - rhs) < 1e-4 * (abs(r["W_mag"][0]) + dKE)


@pytest.mark.parametrize("rule", ["flux", "energy"])
def test_inductor_junction_and_loop(fmu_paths, rule):
    # No eddy, armature held: L_c = N^2 / R_m. Join at t = 10 ms with i_2 = 0.5 A.
    N, Aeq, l, Rc = P["N"], P["A_eq"], P["l"], P["R_c"]
    Lc, Ls, i2 = N**2 * MU0 * Aeq / l, 2.0, 0.5
    t_j = 0.01
    drive = dict(
        V_th=12.0,
        R_th=lambda t: 500.0 if t < t_j - 1e-12 else 0.0,
        L_th=lambda t: 0.0 if t < t_j - 1e-12 else Ls,
        i_join=i2,
    )
    params = dict(P, junction=0 if rule == "flux" else 1)
    t, r = run(fmu_paths["coil"], 0.05, 1e-3, OUT, params=params, inputs=drive)
    i1 = 12.0 / 554.5
    ia = (Lc * i1 + Ls * i2) / (Lc + Ls) if rule == "flux" else np.sqrt((Lc * i1**2 + Ls * i2**2) / (Lc + Ls))
    after = t >= t_j
    tt = t[after] - t_j
    i_ex = 12.0 / Rc + (ia - 12.0 / Rc) * np.exp(-Rc * tt / (Lc + Ls))
    assert rel(r["i"][after], i_ex) < 1e-7
    loss = 0.5 * Lc * Ls / (Lc + Ls) * (i1 - i2) ** 2 if rule == "flux" else 0.0
    assert r["E_join"][-1] == pytest.approx(loss, rel=1e-9, abs=1e-12)


def test_capacitor_in_the_loop(fmu_paths):
    # Series RLC from the stand-by state: at t_c the drive becomes V_up - V_C0 with 1/C;
    # the coil integrates the capacitor charge itself (exact coupling).
    N, Aeq, l, Rc = P["N"], P["A_eq"], P["l"], P["R_c"]
    Lc, C, Vup, VC0, t_c = N**2 * MU0 * Aeq / l, 2e-4, 95.0, 5.0, 0.004
    drive = dict(
        V_th=lambda t: 12.0 if t < t_c - 1e-12 else Vup - VC0,
        R_th=lambda t: 500.0 if t < t_c - 1e-12 else 0.0,
        S_th=lambda t: 0.0 if t < t_c - 1e-12 else 1 / C,
    )
    t, r = run(fmu_paths["coil"], 0.06, 1e-3, OUT, params=P, inputs=drive)
    i0 = 12.0 / 554.5
    # states [i, v_C, 1]: L i' = (Vup - VC0) - Rc i - (v_C - VC0)... v_C measured from V_C0
    A = np.array([[-Rc / Lc, -1 / Lc, (Vup - VC0) / Lc], [1 / C, 0, 0], [0, 0, 0]])
    after = t >= t_c
    ys = np.array([expm(A * (tk - t_c)) @ [i0, 0.0, 1.0] for tk in t[after]])
    assert rel(r["i"][after], ys[:, 0]) < 1e-7
