"""Capacitor and supplementary-inductor activation in the FEM (fem.activation) against
the lumped reference (cosim.reference), laminated armature held at contact."""

import math
from pathlib import Path

import numpy as np
import pytest

from cosim.fem_case import build, load_case
from cosim.reference import simulate as lumped
from cosim.scenario import load_scenario
from fem.activation import Circuit, junction, run_activation
from fem.statics import solve_static

REPO = Path(__file__).resolve().parents[2]
CASE = REPO / "data" / "fem" / "cases" / "default.toml"
COARSE = ["mesh.h_core=2e-3", "mesh.h_air=1.6e-2", "mesh.h_skin=2.5e-4", "materials.armature=laminated"]
H, T, T_ACT = 2e-4, 0.04, 0.01

VARIANTS = [
    dict(activation="capacitor", V_up=95.0, C=500e-6, V_C0=0.0),
    dict(activation="capacitor", V_up=95.0, C=200e-6, V_C0=20.0),
    dict(activation="inductor", L_s=0.1, i_2=0.5, junction="flux"),
    dict(activation="inductor", L_s=0.1, i_2=0.5, junction="energy", R_s=5.0),
]


@pytest.fixture(scope="module")
def lock():
    """The coarse laminated lock and the lumped core length giving the FEM's own
    stand-by inductance (so the lumped coil is the FEM's inductance exactly)."""
    _, P = build(load_case(CASE, COARSE))
    L = solve_static(P, 12.0 / 554.5).L
    l_eff = 870**2 * 4e-7 * math.pi * 0.0016 / L - 12.6e-6
    return P, l_eff


def _lumped(kw, l_eff):
    sets = [
        "coil.N=870",
        "coil.A_eq=0.0016",
        f"coil.l={l_eff!r}",
        "coil.x0=1.26e-5",
        "coil.R_c=54.5",
        "coil.m=1.6",
        "detector.method=none",
        "load.F=0.0",
        f"run.stop_time={T}",
        f"run.output_interval={H}",
        f"circuit.t_trigger={T_ACT}",
        "circuit.i_safe=100.0",
        "circuit.R_on=0.0",
    ] + [f"circuit.{k}={v}" for k, v in kw.items()]
    return lumped(load_scenario(REPO / "data" / "scenarios" / "activation_capacitor.toml", sets))


@pytest.mark.parametrize("kw", VARIANTS, ids=lambda kw: "-".join(map(str, kw.values()))[:40])
def test_fem_activation_matches_the_lumped_reference(lock, kw):
    P, l_eff = lock
    r = run_activation(P, 54.5, Circuit(t_activate=T_ACT, **kw), H, int(round(T / H)))
    ref = _lumped(kw, l_eff)
    i = r.columns["i"]
    i_ref = np.interp(r.time, ref.time, ref.columns["i"])
    # the laminated FEM is the lumped coil with its own inductance: the current agrees
    # to 1 % of its range (measured 1e-6: BDF2's error); the sample at the switching
    # instant is left out (the current jumps at an inductor junction there)
    off = np.abs(r.time - T_ACT) > 1e-9
    assert np.max(np.abs(i - i_ref)[off]) < 0.01 * np.ptp(i)
    assert r.t_act == pytest.approx(T_ACT)
    b = r.books()
    assert abs(b["rel_mismatch"]) < 0.01  # measured 0.04-0.19 %
    if kw["activation"] == "capacitor":
        v_ref = np.interp(r.time, ref.time, ref.columns["v_C"])
        assert np.max(np.abs(r.columns["v_C"] - v_ref)[r.time > T_ACT]) < 0.01 * 95.0
        assert b["dE_C"] > 0
    else:
        assert (b["spark"] > 1e-3) == (kw["junction"] == "flux")


def test_junction_rules_against_the_inductance_algebra(lock):
    # with no conductor the field is L i: flux rule i_a = (L i + L_s i_2)/(L + L_s),
    # energy rule (L + L_s) i_a^2 = L i^2 + L_s i_2^2 (thesis 5.68), to rounding
    P, _ = lock
    i0 = 12.0 / 554.5
    st = solve_static(P, i0)
    L = st.L
    A_f, i_f, sp_f = junction(P, st.A, 0.1, 0.5, "flux")
    A_e, i_e, sp_e = junction(P, st.A, 0.1, 0.5, "energy")
    assert i_f == pytest.approx((L * i0 + 0.05) / (L + 0.1), rel=1e-9)
    assert i_e == pytest.approx(math.sqrt((L * i0**2 + 0.1 * 0.25) / (L + 0.1)), rel=1e-9)
    assert P.psi(A_f) == pytest.approx(L * i_f, rel=1e-9)
    assert abs(sp_e) < 1e-12 and sp_f == pytest.approx(
        0.5 * L * 0.1 / (L + 0.1) * (0.5 - i0) ** 2, rel=1e-9
    )  # the classic loss


def test_fem_run_cli_with_capacitor_activation(cli, tmp_path):
    import json

    out = tmp_path / "cap"
    sets = COARSE + [
        "run.stop_time=0.02",
        "run.output_interval=1e-3",
        "solver.step=2e-4",
        "solver.t_activate=0.005",
        "circuit.activation=capacitor",
        "circuit.C=5e-4",
        "run.initial=standby",
    ]
    code, _, err = cli("fem", "run", CASE, "--out", out, *[a for s in sets for a in ("--set", s)])
    assert code == 0, err
    s = json.loads((out / "summary.json").read_text())
    assert s["energy_balance_ok"] and s["energy_dE_C"] > 0


@pytest.mark.parametrize(
    "setting, words",
    [
        (
            ["circuit.activation=capacitor", "solver.t_activate=0.01", "circuit.suppression=diode"],
            "circuit.suppression",
        ),
        (
            ["circuit.activation=inductor", "solver.t_activate=0.01", "materials.core_model=bh"],
            "materials.core_model",
        ),
        (["circuit.junction=magic"], "circuit.junction"),
        (["circuit.C=-1.0"], "circuit.C"),
    ],
)
def test_bad_circuit_keys_exit_2(cli, tmp_path, setting, words):
    code, _, err = cli(
        "fem", "run", CASE, "--out", tmp_path / "bad", *[a for s in setting for a in ("--set", s)]
    )
    assert code == 2 and words in err and len(err.strip().splitlines()) == 1


@pytest.mark.slow
@pytest.mark.parametrize("kw", VARIANTS[::2], ids=["capacitor", "inductor-flux"])
def test_full_size_activation_matches_the_lumped_reference(kw):
    # default mesh (coarse twin above)
    _, P = build(load_case(CASE, ["materials.armature=laminated"]))
    L = solve_static(P, 12.0 / 554.5).L
    l_eff = 870**2 * 4e-7 * math.pi * 0.0016 / L - 12.6e-6
    r = run_activation(P, 54.5, Circuit(t_activate=T_ACT, **kw), H, int(round(T / H)))
    ref = _lumped(kw, l_eff)
    i_ref = np.interp(r.time, ref.time, ref.columns["i"])
    off = np.abs(r.time - T_ACT) > 1e-9
    assert np.max(np.abs(r.columns["i"] - i_ref)[off]) < 0.01 * np.ptp(r.columns["i"])
    assert abs(r.books()["rel_mismatch"]) < 0.01


def test_ctrl_c_keeps_the_steps_done(lock):
    # run_activation records through the FEM's one step log: a KeyboardInterrupt (raised
    # here by the progress callback after 30 % of the steps) ends the run with the rows
    # done, equal to those of the uninterrupted run
    P, _ = lock
    kw = VARIANTS[0]
    n = 50
    whole = run_activation(P, 54.5, Circuit(t_activate=0.004, **kw), H, n)

    def stop(frac):
        if frac >= 0.3:
            raise KeyboardInterrupt

    part = run_activation(P, 54.5, Circuit(t_activate=0.004, **kw), H, n, progress=stop)
    assert part.interrupted and not whole.interrupted
    k = part.time.size
    assert 1 < k < n + 1
    assert np.array_equal(part.columns["i"], whole.columns["i"][:k])
    assert np.array_equal(part.time, whole.time[:k])
