"""Numpy assembly of the B-H regions (fem.iron) against scikit-fem's (fem.assembly)."""

from pathlib import Path

import numpy as np
import pytest

from cosim.fem_case import build, load_case
from fem.iron import IronPart
from fem.statics import solve_static

SEP = Path(__file__).resolve().parents[2] / "data" / "fem" / "cases" / "separation.toml"
COARSE = ["mesh.h_core=2e-3", "mesh.h_air=1.6e-2", "mesh.h_skin=2.5e-4", "mesh.skin_time=4e-3"]
BH = ["materials.core_model=bh", "materials.armature_model=bh"]


@pytest.fixture(scope="module")
def problem():
    _, P = build(load_case(SEP, COARSE + BH + ["materials.armature=solid"]))
    return P


@pytest.mark.parametrize("scale", [1.0, 8.0])
def test_iron_part_is_the_skfem_assembly_of_the_bh_regions(problem, scale):
    # the static field of 0.5 A (max |B| about 2 T) and 8x it (deep saturation, beyond
    # the curve's last point): the numpy load, tangent and energies equal the scikit-fem
    # assembly of the whole problem minus its linear regions to rounding (1e-12 of the
    # largest entry; the load's sum cancels to 5e-13 of K A's largest entry)
    P = problem
    A = scale * solve_static(P, 0.5).A
    ir = IronPart(P)
    K_lin = P.stiffness() - ir.stiffness()  # zero-field stiffness minus its B-H share
    KA = P.stiffness(A) @ A
    assert np.abs(K_lin @ A + ir.load(A) - KA).max() <= 1e-11 * np.abs(KA).max()
    T = P.tangent(A)
    assert abs(K_lin + ir.tangent(A) - T).max() <= 1e-12 * abs(T).max()
    assert abs(K_lin + ir.stiffness(A) - P.stiffness(A)).max() <= 1e-12 * abs(T).max()
    W = P.energy(A)
    w, work = ir.energy_and_work(A)
    assert abs(0.5 * P.k * A @ (K_lin @ A) + P.k * w - W) <= 1e-11 * W
    assert work == pytest.approx(A @ ir.load(A), rel=1e-12)
    assert ir.energy_and_work(A, ir.evaluate(A)[1:]) == pytest.approx((w, work), rel=1e-14)
