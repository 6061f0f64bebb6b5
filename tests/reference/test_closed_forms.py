"""The monolithic reference against closed-form solutions of its sub-problems."""

import math

import numpy as np
import pytest
from scipy.linalg import expm

from cosim.lumped.coil import CoilParams
from cosim.lumped.constants import MU0
from cosim.lumped.eddy_cells import EddyCells
from cosim.reference import junction_current, simulate
from cosim.thesis_data import scenario

COIL = {"N": 500.0, "A_eq": 0.002, "l": 1e-4, "R_c": 100.0, "m": 0.2}  # Table 5.1


def test_rl_step_response_5_62():
    # Switch-on from zero, armature held: i = V/(R+R')(1 - exp(-t/tau)), tau = L/(R+R').
    sc = scenario(
        "test",
        run={"stop_time": 0.05, "output_interval": 1e-4, "initial": "zero"},
        coil=COIL,
        circuit={"V_sup": 12.0, "Z_x": 500.0, "activation": "none"},
    )
    res = simulate(sc)
    L = MU0 * 500.0**2 * 0.002 / 1e-4
    exact = 12.0 / 600.0 * (1.0 - np.exp(-res.time * 600.0 / L))
    # rtol 1e-10 in the integrator; 1e-6 of the final current is our bound
    assert np.max(np.abs(res.columns["i"] - exact)) < 1e-6 * (12.0 / 600.0)
    assert np.all(res.columns["x"] == 0.0)


def test_free_flight_5_19():
    # No current (switch-on from zero with a negligible supply): x = F (t - t0)^2 / (2 m).
    sc = scenario(
        "test",
        run={"stop_time": 0.03, "output_interval": 1e-4, "initial": "zero"},
        coil=COIL,
        circuit={"V_sup": 1e-9, "Z_x": 0.0, "activation": "none"},
        load={"kind": "step", "F": 16.0, "t_start": 0.01},
    )
    res = simulate(sc)
    s = np.clip(res.time - 0.01, 0.0, None)
    exact = 16.0 * s**2 / (2 * 0.2)
    after = res.time > 0.011
    assert np.max(np.abs(res.columns["x"][after] / exact[after] - 1.0)) < 1e-6
    assert np.all(res.columns["x"][res.time <= 0.01] == 0.0)


def _coil_L(L_c):
    N, A = 870.0, 0.0016
    return CoilParams(N=N, A_eq=A, l=MU0 * N**2 * A / L_c, x0=0.0, R_c=54.5, m=1.58)


@pytest.mark.parametrize("i1,i2,Lc,Ls", [(0.02, 0.5, 20.0, 0.1), (0.05, 1.0, 3.0, 2.0), (0.0, 0.3, 1.0, 1.0)])
def test_inductor_join_closed_forms(i1, i2, Lc, Ls):
    coil = _coil_L(Lc)
    phi = coil.flux_for_current(i1, 0.0)
    _, ia_flux = junction_current(coil, phi, np.zeros(0), 0.0, Ls, i2, "flux")
    _, ia_energy = junction_current(coil, phi, np.zeros(0), 0.0, Ls, i2, "energy")
    assert ia_flux == pytest.approx((Lc * i1 + Ls * i2) / (Lc + Ls), rel=1e-12)
    assert ia_energy == pytest.approx(math.sqrt((Lc * i1**2 + Ls * i2**2) / (Lc + Ls)), rel=1e-12)  # 5.68
    assert ia_energy >= ia_flux  # the flux rule loses the spark energy


def test_inductor_join_with_eddy_cells_conserves_what_it_says():
    coil = CoilParams(
        870.0, 0.0016, 6.11e-5, 1e-5, 54.5, 1.58, EddyCells(np.array([2e5, 5e5]), np.array([200.0, 50.0]))
    )
    phik = np.array([3e-4, 2e-4])
    phi, x, Ls, i2 = 4e-4, 1e-4, 0.1, 0.5
    p, ia = junction_current(coil, phi, phik, x, Ls, i2, "flux")
    assert ia == pytest.approx(coil.current(p, phik, x), rel=1e-12)
    assert coil.N * p + Ls * ia == pytest.approx(coil.N * phi + Ls * i2, rel=1e-12)
    p, ia = junction_current(coil, phi, phik, x, Ls, i2, "energy")
    e0 = coil.magnetic_energy(phi, phik, x) + 0.5 * Ls * i2**2
    assert coil.magnetic_energy(p, phik, x) + 0.5 * Ls * ia**2 == pytest.approx(e0, rel=1e-10)


def test_inductor_join_in_a_run_matches_closed_form():
    # Armature held (no force), activation forced at 10 ms: the current jumps to the flux rule's value.
    sc = scenario(
        "test",
        run={"stop_time": 0.0102, "output_interval": 1e-4},
        coil=COIL,
        circuit={
            "V_sup": 12.0,
            "Z_x": 500.0,
            "activation": "inductor",
            "L_s": 0.1,
            "i_2": 0.5,
            "i_safe": 5.0,
            "t_trigger": 0.01,
        },
    )
    res = simulate(sc)
    Lc = MU0 * 500.0**2 * 0.002 / 1e-4
    j = int(np.argmin(np.abs(res.time - 0.01)))
    assert res.columns["i"][j] == pytest.approx((Lc * 0.02 + 0.1 * 0.5) / (Lc + 0.1), rel=1e-9)
    assert res.summary["E_spark"] > 0


def test_capacitor_activation_is_the_rlc_response():
    # Armature held (F = 0), capacitor activation from 10 ms on: L di/dt + R i + v_C = V_up,
    # C dv_C/dt = i with i(0) = i_sb and v_C(0) = V_C0; closed form by the matrix exponential.
    V_up, C, VC0 = 40.0, 500e-6, 3.0
    sc = scenario(
        "test",
        run={"stop_time": 0.06, "output_interval": 1e-4},
        coil=COIL,
        circuit={
            "V_sup": 12.0,
            "Z_x": 500.0,
            "activation": "capacitor",
            "V_up": V_up,
            "C": C,
            "V_C0": VC0,
            "i_safe": 10.0,
            "t_trigger": 0.01,
        },
    )
    res = simulate(sc)
    L, R = MU0 * 500.0**2 * 0.002 / 1e-4, 100.0
    A = np.array([[-R / L, -1.0 / L, V_up / L], [1.0 / C, 0.0, 0.0], [0.0, 0.0, 0.0]])
    z0 = np.array([12.0 / 600.0, VC0, 1.0])
    after = res.time >= 0.01
    exact = np.array([(expm(A * (t - 0.01)) @ z0)[0] for t in res.time[after]])
    scale = np.max(np.abs(exact))
    assert np.max(np.abs(res.columns["i"][after] - exact)) < 1e-6 * scale
    assert (
        np.max(
            np.abs(
                res.columns["v_C"][after][1:] - [(expm(A * (t - 0.01)) @ z0)[1] for t in res.time[after][1:]]
            )
        )
        < 1e-6 * V_up
    )


def test_one_eddy_cell_step_response_by_matrix_exponential(tmp_path):
    # Armature held, one eddy cell (R_e, G_e), switch-on from zero: a linear 2-state system
    # i = ((R_m + R_e) phi - R_e phi_1)/N, N dphi/dt = V - R_c i, dphi_1/dt = R_e (phi - phi_1)/G_e.
    N, A, l, Rc, V = 500.0, 0.002, 1e-4, 100.0, 12.0
    Re, Ge = 2e5, 100.0
    cal = tmp_path / "cell.toml"
    cal.write_text(f"[eddy]\nR_e = [{Re}]\nG_e = [{Ge}]\n")
    sc = scenario(
        "test",
        run={"stop_time": 0.03, "output_interval": 1e-3, "initial": "zero"},
        coil=dict(COIL, eddy="calibration", calibration=str(cal)),
        circuit={"V_sup": V, "Z_x": 0.0, "activation": "none"},
    )
    res = simulate(sc)
    Rm = l / (MU0 * A)
    M = np.array([[-Rc * (Rm + Re) / N**2, Rc * Re / N**2, V / N], [Re / Ge, -Re / Ge, 0.0], [0.0, 0.0, 0.0]])
    exact = np.array([expm(M * t) @ np.array([0.0, 0.0, 1.0]) for t in res.time])
    assert np.max(np.abs(res.columns["phi"] - exact[:, 0])) < 1e-7 * np.max(exact[:, 0])
    # the eddy cell delays the flux against the same coil without it (tau = L/R)
    no_eddy = (V / Rc) * N / Rm * (1 - np.exp(-res.time * Rc * Rm / N**2))
    assert np.all(res.columns["phi"][1:] < no_eddy[1:])
