"""`selfsense demo` (UL 1034 at 35 in, laminated vs solid, co-simulation on the FEM table
coil) and the UL 1034 outcomes we record: the 35 in test with i_sb = 50 mA holds and the
current reaches i_n within tens of milliseconds of activation."""

import json

import pytest

from cosim.commands.demo import DEMO_SCENARIOS, ramp_time, verdict
from cosim.master import cosimulate
from cosim.scenario import load_scenario
from cosim.thesis_data import DATA, values


def test_demo_table_and_plots(cli, fmu_dir, tmp_path):
    code, out, err = cli("demo", "--out", tmp_path, "--fmus", fmu_dir)
    assert code == 0, err
    assert "laminated" in out and "solid" in out and "E_activation" in out
    lam = json.loads((tmp_path / "ul1034_35in_table" / "summary.json").read_text())
    sol = json.loads((tmp_path / "ul1034_35in_solid_table" / "summary.json").read_text())
    assert lam["held"] and lam["engine"] == "cosim"
    # the calibrated table coil, not the analytic law; each run's dip, alarm, activation
    # and verdict printed
    for label, s in (("laminated", lam), ("solid", sol)):
        sc = load_scenario(s["scenario"])
        assert sc["coil"]["model"] == "table" and sc["coil"]["table"].endswith("tables_linear.csv")
        line = next(ln for ln in out.splitlines() if ln.startswith(f"{label}: V_sens dip"))
        assert f"alarm at {s['t_detect'] * 1e3:.1f} ms" in line
        assert line.endswith("HELD: the 35 in test passes")
        assert s["t_detect"] is not None and s["t_activate"] is not None
    # the FEM-calibrated cells on the armature's flux, through the coil FMU's cell_flux
    sol_coil = load_scenario(sol["scenario"])["coil"]
    assert sol_coil["calibration"].endswith("fem_solid.toml") and sol_coil["cell_flux"] == "armature"
    # the solid armature's eddy cells slow the flux: larger opening, later restoration
    assert sol["x_max"] > lam["x_max"] and sol["t_safe"] > lam["t_safe"]
    assert sol["E_eddy"] > 0 and lam["E_eddy"] == 0
    assert (tmp_path / "ul1034_laminated_vs_solid.png").stat().st_size > 1000
    assert (tmp_path / "ul1034_35in_table" / "signals.png").is_file()


def test_the_table_coil_breaks_at_the_thesis_95_v(fmu_dir):
    # the demo's laminated scenario at Table 6.2's 95 V instead of its 120 V breaks: the
    # FEM table's force is 1-4 % below the analytic one and the ram wins (x_max 44.6 mm
    # at 0.25 s, reference engine); the alarm fires at the same sample, too late to help,
    # and the verdict line says so
    path = DATA / "scenarios" / f"{DEMO_SCENARIOS[0][1]}.toml"
    sc = load_scenario(path, ["circuit.V_up=95", "run.stop_time=0.2"])
    s = cosimulate(sc, fmu_dir).summary
    assert not s["held"] and s["x_max"] > 2 * sc["run"]["x_fail"]  # 29 mm at 0.2 s
    assert s["t_detect"] == pytest.approx(0.089, abs=1e-9)
    line = verdict("laminated", s, 0.1, 0.12)
    assert line.endswith("NOT HELD: the armature left the pole face, the 35 in test fails")


@pytest.mark.parametrize("name, thesis_key", [("ul1034_35in", "t_ramp_35"), ("ul1034_39in", "t_ramp_39")])
def test_ul1034_ramp_to_nominal_current(name, thesis_key, fmu_dir):
    # the ramp as the thesis measured it: the final crossing of i_n after activation
    # (summary t_ramp_i_n), with the high voltage kept until the flux is L0 i_n; a 30 kg
    # door mass at the lock, with which both pull-backs hold (13.3 kg breaks at 39 in)
    sc = load_scenario(DATA / "scenarios" / f"{name}.toml", ["circuit.i_safe=0.22", "coil.m_door=30"])
    i_sb = sc["circuit"]["V_sup"] / (sc["coil"]["R_c"] + sc["circuit"]["Z_x"])
    assert i_sb == pytest.approx(0.05, rel=1e-3)
    r = cosimulate(sc, fmu_dir)
    s = r.summary
    t_first = ramp_time(r.time, r.columns["coil.i"], s["t_activate"])
    # the final crossing falls where the flux rule restores (within a step), long after
    # the first crossing of the open gap; a ramp 20 % off fails the 2 % band
    assert s["t_ramp_i_n"] == pytest.approx(s["t_safe"] - s["t_activate"], rel=0.02)
    assert s["t_ramp_i_n"] > 5 * t_first
    # measured: 50.7 ms (35 in) and 52.3 ms (39 in) against
    # the thesis's 20 and 25 ms: the lumped coil with 1400 N at 100 mA has L0 = 20.6 H,
    # so even held at the pole face the ramp takes 40 ms (docs/thesis-notes.md)
    thesis = values("settings_text")[thesis_key]
    assert 1.5 * thesis < s["t_ramp_i_n"] < 3.0 * thesis
    assert s["held"] and s["x_max"] < 2e-3


def test_demo_figure_zooms_on_the_standby_dip_with_the_alarm_level(fmu_dir):
    import matplotlib.pyplot as plt
    import numpy as np

    from cosim.commands.demo import compare_figure
    from cosim.gallery.figure import layout_problems

    sc = load_scenario(DATA / "scenarios" / "ul1034_35in.toml", ["run.stop_time=0.12"])
    r = cosimulate(sc, fmu_dir)
    fig = compare_figure([("laminated", r)], sc["detector"]["threshold"])
    zoom = next(ax for ax in fig.axes if ax.get_ylabel() == "V_sens, stand-by dip (V)")
    levels = [ln.get_ydata()[0] for ln in zoom.get_lines() if "mV" in ln.get_label()]
    assert levels == [pytest.approx(r.summary["V_sb"] - 0.12)]
    t_det = r.summary["t_detect"] * 1e3
    lo, hi = zoom.get_xlim()
    assert lo < t_det < hi and hi - lo == pytest.approx(15.0)  # 10 ms before, 5 ms after
    # the y-range shows the dip down to the alarm level, not the 95 V of activation
    y0, y1 = zoom.get_ylim()
    assert y0 < r.summary["V_sb"] - 0.12 and y1 < r.summary["V_sb"] + 0.1
    standby = np.asarray(r.columns["circuit.mode"]) == 0
    t = r.time * 1e3
    seen = np.asarray(r.columns["coil.V_sens"])[standby & (t > lo) & (t < hi)]
    assert seen.min() <= r.summary["V_sb"] - 0.12 + 0.02  # the dip reaches (about) the level
    assert layout_problems(fig) == []
    plt.close(fig)
