"""Each FMU driven alone with the inputs of the monolithic reference (cosim.reference)
reproduces its part of the reference at the default step (1e-4 s) within 1e-4 relative.

The reference integrates the whole lock as one stiff system with exact events; here
each FMU gets, at every communication point, the reference's values of its inputs
(held over the step) and its outputs are compared with the reference's columns. Mode
changes are put on the communication grid (t_trigger, t_switch) where the comparison
is meant to be exact; where the FMU's switch necessarily lands on a later
communication point (restoration) the difference is checked against its explanation.
"""

import math

import numpy as np
import pytest
from fmu_master import run
from scipy.integrate import cumulative_trapezoid

from cosim.lock_params import load_params
from cosim.lumped.loads import load_function
from cosim.reference import coil_from_scenario, simulate
from cosim.scenario import load_scenario

H = 1e-4
DATA = __import__("pathlib").Path(__file__).parents[2] / "data" / "scenarios"


def rel(a, b):
    """Max-norm error relative to the signal's size."""
    return float(np.max(np.abs(np.asarray(a) - b)) / np.max(np.abs(b)))


SCENARIO = """
[run]
stop_time = 0.06
output_interval = 1e-4
seed = 3
[coil]
x0 = 2e-5
eddy = "calibration"
calibration = "{cal}"
[circuit]
V_sup = 12.2
Z_x = 500.0
activation = "{act}"
V_up = 95.0
C = 2e-4
V_C0 = 5.0
L_s = 0.5
i_2 = 0.4
junction = "{junction}"
i_safe = 50.0
t_trigger = 0.02
[detector]
method = "none"
[load]
kind = "step"
F = 120.0
t_start = 0.01
"""


def coil_drive(sc, mode):
    """The circuit's Thevenin drive (fmus/README.md) for the reference's mode column."""
    c = sc["circuit"]
    act = mode == 1
    V_act = {"direct": c["V_up"], "capacitor": c["V_up"] - c["V_C0"]}.get(c["activation"], c["V_sup"])
    V = np.where(act, V_act, c["V_sup"])
    R = np.where(mode == 0, c["Z_x"], c["R_on"] + (c["R_s"] if c["activation"] == "inductor" else 0.0) * act)
    L = np.where(act & (c["activation"] == "inductor"), c["L_s"], 0.0)
    S = np.where(act & (c["activation"] == "capacitor"), 1.0 / c["C"], 0.0)
    return V, R, L, S


@pytest.mark.parametrize(
    "act, junction", [("direct", "flux"), ("capacitor", "flux"), ("inductor", "flux"), ("inductor", "energy")]
)
def test_coil_alone_reproduces_the_reference(fmu_paths, tmp_path, act, junction):
    cal = tmp_path / "cal.toml"
    cal.write_text("[eddy]\nR_e = [2e7, 5e7]\nG_e = [3e3, 1e4]\n")
    path = tmp_path / "sc.toml"
    path.write_text(SCENARIO.format(cal=cal, act=act, junction=junction))
    sc = load_scenario(path)
    ref = simulate(sc)
    t, col = ref.time, ref.columns
    assert ref.summary["t_activate"] == pytest.approx(0.02)
    V, R, L, S = coil_drive(sc, col["mode"].astype(int))
    idx = lambda tt: int(round(tt / H))  # noqa: E731  (inputs at communication points)
    coil = coil_from_scenario(sc["coil"])
    params = {
        "N": coil.N,
        "A_eq": coil.A_eq,
        "l": coil.l,
        "x0": coil.x0,
        "R_c": coil.R_c,
        "m": coil.m,
        "n_e": 2,
        "R_e[1]": 2e7,
        "R_e[2]": 5e7,
        "G_e[1]": 3e3,
        "G_e[2]": 1e4,
        "junction": 0 if junction == "flux" else 1,
    }
    inputs = {
        "F_ex": lambda tt: col["F_ex"][idx(tt)],
        "V_th": lambda tt: V[idx(tt)],
        "R_th": lambda tt: R[idx(tt)],
        "L_th": lambda tt: L[idx(tt)],
        "S_th": lambda tt: S[idx(tt)],
        "i_join": sc["circuit"]["i_2"],
    }
    tf, r = run(
        fmu_paths["coil"],
        0.06,
        H,
        ["i", "V_sens", "x", "phi", "x_eddy", "contact"],
        params=params,
        inputs=inputs,
    )
    assert np.allclose(tf, t, rtol=0, atol=1e-12)
    assert col["x"].max() > 1e-4  # released, flies, pulled back by the activation
    for k in ("i", "V_sens", "x", "phi"):
        assert rel(r[k], col[k]) < 1e-4, (k, rel(r[k], col[k]))
    # x_eddy = mu0 A sum(theta)/phi cancels like i; the same 1e-4 bound holds
    assert rel(r["x_eddy"], col["x_eddy"]) < 1e-4


def test_circuit_alone_reproduces_the_reference(fmu_paths):
    # UL 1034 at 35 in with a 1 ms switching delay (on the grid), restore = flux
    sc = load_scenario(
        DATA / "ul1034_35in.toml", ["circuit.t_switch=1e-3", "circuit.restore=current", "circuit.i_safe=0.18"]
    )
    ref = simulate(sc)
    t, col, c = ref.time, ref.columns, sc["circuit"]
    t_det, t_act_ref, t_safe = ref.summary["t_detect"], ref.summary["t_activate"], ref.summary["t_safe"]
    assert t_det is not None and t_safe is not None
    q = np.concatenate([[0.0], cumulative_trapezoid(col["i"], t)])
    idx = lambda tt: int(round(tt / H))  # noqa: E731
    params = {
        "V_sup": c["V_sup"],
        "Z_x": c["Z_x"],
        "activation": 1,
        "V_up": c["V_up"],
        "i_safe": c["i_safe"],
        "t_switch": c["t_switch"],
        "R_on": c["R_on"],
    }
    inputs = {
        "i": lambda tt: col["i"][idx(tt)],
        "q": lambda tt: q[idx(tt)],
        "alarm": lambda tt: bool(col["alarm"][idx(tt)]),
        "t_alarm": lambda tt: t_det if col["alarm"][idx(tt)] else -1.0,
    }
    tf, r = run(
        fmu_paths["circuit"],
        sc["run"]["stop_time"],
        H,
        ["mode", "V_th", "R_th", "P_supply", "E_supply", "t_act", "t_restore"],
        params=params,
        inputs=inputs,
    )
    # activation exactly at t_alarm + t_switch
    assert r["t_act"][-1] == pytest.approx(t_act_ref, abs=1e-12)
    # restoration at the communication point after the one that sees i >= i_safe
    t_rest = r["t_restore"][-1]
    assert t_safe < t_rest <= t_safe + 2 * H + 1e-12
    same = r["mode"] == col["mode"]
    assert np.all(same | ((t > t_safe) & (t <= t_rest + 1e-12)))
    # drive and power follow the mode; P_supply = V_mode i is exact
    assert np.array_equal(r["V_th"][same], np.where(col["mode"] == 1, c["V_up"], c["V_sup"])[same])
    assert rel(r["P_supply"][same], col["P_supply"][same]) < 1e-12
    # supply energy: before the restoration within the trapezoid error of q (1e-4); after
    # it, the FMU booked (V_up - V_sup) (q(t_rest) - q(t_safe)) more, at V_up
    pre = t <= t_safe
    assert rel(r["E_supply"][pre], col["E_supply"][pre]) < 1e-4
    q_safe = np.interp(t_safe, t, q)
    extra = (c["V_up"] - c["V_sup"]) * (q[idx(t_rest)] - q_safe)
    post = t >= t_rest
    assert rel(r["E_supply"][post] - extra, col["E_supply"][post]) < 1e-4


def test_detector_alone_reproduces_the_reference(fmu_paths):
    # GLR with learning, seeded noise: the same samples, decisions and alarm time
    sc = load_scenario(DATA / "activation_direct.toml")
    ref = simulate(sc)
    col, d = ref.columns, sc["detector"]
    idx = lambda tt: int(round(tt / H))  # noqa: E731
    params = {
        "method": 1,
        "T_s": d["T_s"],
        "M": d["M"],
        "h": d["h"],
        "noise_sigma": d["noise_sigma"],
        "n_learn": d["n_learn"],
        "seed": sc["run"]["seed"],
        "learn_theta0": d["theta0"] == "learn",
        "learn_sigma": d["sigma"] == "learn",
        "threshold": d["threshold"],
        "adc_lsb": d["adc_lsb"],
    }
    # The reference samples V_sens at t_k before it switches the mode at t_k, but records
    # its columns after the switch: at the alarm sample (activation with t_switch = 0) the
    # sampled value is the stand-by one, V_sup - Z_x i.
    v = col["V_sens"].copy()
    j = int(np.argmax(col["mode"] == 1))
    assert sc["circuit"]["activation"] == "direct" and sc["circuit"]["t_switch"] == 0.0
    v[j] = sc["circuit"]["V_sup"] - sc["circuit"]["Z_x"] * col["i"][j]
    tf, r = run(
        fmu_paths["detector"],
        sc["run"]["stop_time"],
        H,
        ["g", "t_alarm", "alarm"],
        params=params,
        inputs={"V_sens": lambda tt: v[idx(tt)]},
    )
    assert r["t_alarm"][-1] == ref.summary["t_detect"]
    # the FMU's output after the step from t holds the decision of the sample at t
    assert np.allclose(r["g"][1:], col["g"][:-1], rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize(
    "load",
    [
        dict(kind="step", F=16.0, t_start=0.01),
        dict(kind="pulse", F_peak=1400.0, t_start=0.005, duration=0.02),
        dict(kind="ul1034", t_start=0.005),
        dict(kind="ul1034", t_start=0.005, buffer_c=0.5, pullback=0.99),
    ],
)
def test_load_alone_reproduces_the_reference(fmu_paths, tmp_path, load):
    body = "\n".join(f"{k} = {v!r}".replace("'", '"') for k, v in load.items())
    path = tmp_path / "sc.toml"
    path.write_text(f"[run]\nstop_time = 0.06\n[load]\n{body}\n")
    sc = load_scenario(path)
    f, _ = load_function(load_params(sc["load"]))
    L = sc["load"]
    kinds = {"step": 0, "pulse": 1, "table": 2, "ul1034": 3}
    params = {
        k: L[k]
        for k in (
            "F",
            "t_start",
            "F_peak",
            "duration",
            "pullback",
            "ram_mass",
            "cable_length",
            "buffer_k",
            "buffer_n",
            "buffer_c",
            "transfer",
        )
    }
    params["kind"] = kinds[L["kind"]]
    t, r = run(fmu_paths["load"], 0.06, H, ["F_ex"], params=params)
    ref = np.array([f(tt) for tt in t])
    assert math.isclose(np.max(ref), np.max(r["F_ex"]), rel_tol=1e-4)
    assert rel(r["F_ex"], ref) < 1e-4


@pytest.mark.parametrize("scenario", ["ul1034_35in", "activation_direct", "ul1034_35in_solid_table"])
def test_cosimulation_against_the_reference(fmu_paths, scenario):
    # The four FMUs coupled (parameters of the scenario as selfsense run maps them,
    # cosim.fmu_system: eddy cells, the table file and the flux rule's L_0 of a table
    # coil; the load's output derivatives passed to the coil) against the monolithic
    # reference on a shipped scenario, with a switching delay of 1 ms (on the
    # communication grid, >= 2 H): the alarm sample, the activation and the whole motion
    # up to the restoration agree; the restoration itself lands one or two communication
    # points after the crossing. ul1034_35in_solid_table: the demo's solid armature (FEM
    # table, six cells on the armature's flux), which holds with the delay.
    from fmu_master import cosimulate

    from cosim.fmu_system import lock_system

    sc = load_scenario(DATA / f"{scenario}.toml", ["circuit.t_switch=1e-3"])
    ref = simulate(sc)
    rec = ["coil.x", "coil.i", "circuit.t_act", "circuit.t_restore", "detector.t_alarm"]
    t, r = cosimulate(fmu_paths, lock_system(sc).params, sc["run"]["stop_time"], H, rec)
    s = ref.summary
    assert r["detector.t_alarm"][-1] == pytest.approx(s["t_detect"], abs=1e-12)
    assert r["circuit.t_act"][-1] == pytest.approx(s["t_activate"], abs=1e-12)
    t_rest = r["circuit.t_restore"][-1]
    if s["t_safe"] is not None:
        # a margin crossing lands one or two points later; the fallback t_act_max is on the grid
        lo = s["t_safe"] - 1e-12 if s["restore_cause"] == "t_act_max" else s["t_safe"]
        assert lo < t_rest <= s["t_safe"] + 2 * H + 1e-12
        until = t <= s["t_safe"]
    else:
        assert t_rest == -1.0
        until = t >= 0
    # 1e-4 relative: the coil's and the reference's solver tolerances are 1e-9 / 1e-10
    assert rel(r["coil.i"][until], ref.columns["i"][until]) < 1e-4
    assert rel(r["coil.x"][until], ref.columns["x"][until]) < 1e-4
    assert r["coil.x"].max() == pytest.approx(s["x_max"], rel=1e-4)
    assert (r["coil.x"][-1] < sc["run"]["x_fail"]) == s["held"]


def test_cosimulation_without_switching_delay_activates_two_steps_late(fmu_paths):
    # t_switch = 0: the reference activates at the alarm sample; this Jacobi master two
    # communication steps later (the alarm is an output of the detector's step from t_k,
    # the circuit sees it at t_k + H and switches at the end of its next step).
    from fmu_master import cosimulate

    from fmus.parameters import fmu_parameters

    sc = load_scenario(DATA / "ul1034_35in.toml")
    ref = simulate(sc)
    t, r = cosimulate(fmu_paths, fmu_parameters(sc), 0.15, H, ["coil.x", "circuit.t_act"])
    assert r["circuit.t_act"][-1] == pytest.approx(ref.summary["t_activate"] + 2 * H, abs=1e-12)
    # the armature moves further: x_max +88 % at H = 1e-4 s (measured; +29 % at 5e-5 s,
    # +13 % at 2.5e-5 s)
    assert 1.0 < r["coil.x"].max() / ref.summary["x_max"] < 2.0


def test_cosimulation_converges_to_the_reference_first_order(fmu_paths):
    # t_switch = 0: x_max of the coupled FMUs against the reference for H = 1e-4, 5e-5,
    # 2.5e-5 s (errors 25 %, 12 %, 6 %): slope of log error vs log H near 1 (measured 1.04)
    from fmu_master import cosimulate

    from fmus.parameters import fmu_parameters

    sc = load_scenario(DATA / "activation_direct.toml")
    x_ref = simulate(sc).summary["x_max"]
    Hs = np.array([1e-4, 5e-5, 2.5e-5])
    err = [
        abs(cosimulate(fmu_paths, fmu_parameters(sc), 0.1, h, ["coil.x"])[1]["coil.x"].max() - x_ref) / x_ref
        for h in Hs
    ]
    slope = np.polyfit(np.log(Hs), np.log(err), 1)[0]
    assert 0.85 < slope < 1.15, (err, slope)
