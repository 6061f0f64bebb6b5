"""1-D diffusion into a conducting slab against the analytic series solution."""

import numpy as np
import pytest

from fem.slab import slab_B, slab_flux, solve_slab

T = 0.1  # s, with a = mu = sigma = 1: tau_1 = 4/pi^2 = 0.405 s


def _slope(h, e):
    return np.polyfit(np.log(h), np.log(e), 1)[0]


def test_series_solution_sane():
    # the flux from the series equals the integral of the series field
    X = np.linspace(0, 1, 4001)
    assert np.trapezoid(slab_B(X, T), X) == pytest.approx(slab_flux(T), rel=1e-6)


def test_error_below_one_percent_and_rates_in_h():
    nxs = np.array([10, 20, 40, 80])
    eB, eF = [], []
    for nx in nxs:
        _, _, flux, err = solve_slab(int(nx), 2e-5, T)
        eB.append(err)
        eF.append(abs(flux / slab_flux(T) - 1))
    assert eB[-1] < 0.01 and eF[-1] < 0.01  # 1 %, our acceptance bound
    # bilinear elements: B (a gradient) converges as h, the flux (energy-like) as h^2
    assert 0.9 < _slope(1 / nxs, eB) < 1.15
    assert 1.8 < _slope(1 / nxs, eF) < 2.2


@pytest.mark.parametrize("scheme, rate", [("euler", 1.0), ("bdf2", 2.0)])
def test_rates_in_time_step(scheme, rate):
    dts = np.array([1e-2, 5e-3, 2.5e-3, 1.25e-3])
    err = [abs(solve_slab(1600, float(dt), T, scheme)[2] / slab_flux(T) - 1) for dt in dts]
    assert err[-1] < 0.01
    assert rate - 0.2 < _slope(dts, err) < rate + 0.3
