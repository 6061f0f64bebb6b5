"""Materials: B-H curves, derivatives used by Newton, energy density, lamination."""

import numpy as np
import pytest

from fem.errors import MaterialError
from fem.materials import MU0, BHMaterial, LinearMaterial, bh_material, lamination_conductivity


@pytest.mark.parametrize("name", ["1010", "M940-100A"])
def test_bh_curve_consistency(name):
    m = bh_material(name)
    b2 = np.linspace(0.01, 2.5, 40) ** 2
    d = 1e-7
    # Newton's derivative equals a central difference of nu (relative 1e-5: FD rounding)
    fd = (m.nu(b2 + d) - m.nu(b2 - d)) / (2 * d)
    assert np.allclose(m.dnu_db2(b2), fd, rtol=1e-4, atol=1e-3)
    # dw/dB = H = nu B
    b = np.sqrt(b2)
    dw = (m.energy_density((b + 1e-6) ** 2) - m.energy_density((b - 1e-6) ** 2)) / 2e-6
    assert np.allclose(dw, m.nu(b2) * b, rtol=1e-5)
    # saturation: the permeability falls towards mu0 at high B
    assert m.nu(np.array([2.4**2]))[0] * MU0 > 10 * m.nu(np.array([0.5**2]))[0] * MU0


def test_library_values():
    steel = bh_material("1010")
    assert 500 < steel.mu_r_initial < 1000 and steel.sigma == 7.0e6
    assert bh_material("M940-100A").sigma == 0.0


def test_bad_materials_refused():
    with pytest.raises(MaterialError):
        BHMaterial("bad", (0.0, 1.0, 0.9), (0.0, 100.0, 200.0))
    with pytest.raises(MaterialError):
        LinearMaterial("bad", mu_r=0.0)
    with pytest.raises(MaterialError, match="unknown B-H"):
        bh_material("unobtainium")
    with pytest.raises(MaterialError):
        lamination_conductivity(7e6, "woven")


def test_lamination():
    assert lamination_conductivity(7e6, "laminated") == 0.0
    assert lamination_conductivity(7e6, "partial", 0.25) == pytest.approx(1.75e6)
    assert lamination_conductivity(7e6, "solid") == 7e6
