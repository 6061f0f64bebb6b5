"""Loads: the UL 1034 ram and the simple kinds."""

import math

import numpy as np
import pytest

from cosim.lock_params import load_params
from cosim.lumped import loads
from cosim.scenario import SCENARIO_SPEC
from cosim.schema import check


def _load(**kw):
    return load_params(check({"load": kw}, {"load": SCENARIO_SPEC["load"]}, "test")["load"])


def test_pendulum_energy_closed_form():
    # h = L - sqrt(L^2 - d^2); 35 in on 1.8 m cables
    h = 1.8 - math.sqrt(1.8**2 - 0.889**2)
    assert loads.ram_energy(0.889) == pytest.approx(45.4 * loads.G * h, rel=1e-12)


def test_ram_defaults_give_the_thesis_peak_and_conserve_energy():
    imp = loads.ram_impact(loads.UL_PULLBACK)
    assert loads.UL_TRANSFER * imp.F_b.max() == pytest.approx(1400.0, rel=1e-4)
    # undamped buffer: the contact force impulse returns the ram with -v0 (momentum 2 M v0)
    impulse = np.trapezoid(imp.F_b, imp.t)
    assert impulse == pytest.approx(2 * 45.4 * imp.v0, rel=1e-4)
    # more energy: higher peak, shorter contact (Fig 6.11)
    imp39 = loads.ram_impact(0.9906)
    assert imp39.F_b.max() > imp.F_b.max() and imp39.t_end < imp.t_end


def test_load_functions():
    f, br = loads.load_function(_load(kind="step", F=16.0, t_start=0.01))
    assert (f(0.0099), f(0.01), br) == (0.0, 16.0, [0.01])
    f, _ = loads.load_function(_load(kind="pulse", F_peak=100.0, t_start=0.0, duration=0.02))
    assert f(0.01) == pytest.approx(100.0) and f(0.03) == 0.0
    f, br = loads.load_function(_load(kind="ul1034", t_start=0.005))
    assert f(0.004) == 0.0
    assert max(f(t) for t in np.linspace(0.005, br[1], 400)) == pytest.approx(1400.0, rel=1e-3)


def test_bad_pullback():
    with pytest.raises(ValueError, match="pullback"):
        loads.ram_speed(2.0, 1.8)


def test_fig_6_11_peak_rises_and_pulse_shortens_with_energy(tmp_path):
    from cosim import figures
    from cosim.gallery.figure import write_figure

    d = figures.get("6.11").compute(fast=True)
    write_figure(d, tmp_path)
    rows = [d.notes[k] for k in d.notes]
    energies, peaks, durations = zip(*rows)
    assert list(energies) == sorted(energies)
    assert list(peaks) == sorted(peaks) and list(durations) == sorted(durations, reverse=True)
    assert peaks[2] == pytest.approx(1400.0, rel=1e-3)  # 35 in: the thesis's peak
