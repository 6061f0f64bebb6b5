"""Geometry defaults, refusal of bad geometry, mesh alignment and export."""

import math

import numpy as np
import pytest

from fem.errors import GeometryError, MeshError
from fem.geometry import EcoreGeometry
from fem.mesh import REGIONS, MeshSpec, build_mesh, graded_points, skin_depth, to_meshio


def test_defaults_match_table_6_1():
    g = EcoreGeometry()
    assert g.A_eq == pytest.approx(0.0016, rel=1e-12)  # eq. 5.7, Table 6.1
    assert g.armature_mass == pytest.approx(1.58, rel=0.01)  # Table 6.1: 1.58 kg


@pytest.mark.parametrize(
    "key, value, words",
    [
        ("w_outer", 0.0, "must be > 0"),
        ("armature_thickness", -0.01, "must be > 0"),
        ("x", -1e-4, "must be >= 0"),
        ("depth", float("nan"), "finite"),
        ("coil_clearance", -0.002, "overlap"),  # coil pushed into the legs
        ("coil_clearance", 0.007, "overlap"),  # coil of zero width
    ],
)
def test_bad_geometry_refused(key, value, words):
    with pytest.raises(GeometryError, match=words) as exc:
        EcoreGeometry(**{key: value})
    assert isinstance(exc.value, ValueError)


def test_mesh_aligned_with_every_interface():
    g = EcoreGeometry()
    tm = build_mesh(g, MeshSpec(h_core=2e-3, h_air=1e-2, h_skin=2e-4))
    from skfem import Basis, ElementQuad0

    area = np.asarray(Basis(tm.mesh, ElementQuad0()).dx.sum(axis=1))
    core = g.centre_leg.area + g.outer_leg.area + g.back_iron.area
    # each element lies in one region, so region areas equal the drawing's areas exactly
    for name, exact in [
        ("core", core),
        ("coil", g.coil.area),
        ("armature", g.armature.area),
        ("gap", g.gap * g.x_outer),
    ]:
        assert area[tm.region == REGIONS[name]].sum() == pytest.approx(exact, rel=1e-9)
    # every part boundary is a grid line
    for v in (g.w_centre_half, g.coil.x0, g.coil.x1, g.x_outer):
        assert np.min(abs(tm.xs - v)) < 1e-15
    for v in (-g.gap - g.armature_thickness, -g.gap, 0.0, g.coil.y0, g.h_window, g.y_top):
        assert np.min(abs(tm.ys - v)) < 1e-15
    # gap band: its own rows, n_gap elements
    assert tm.ys[tm.gap_rows[0]] == pytest.approx(-g.gap) and tm.ys[tm.gap_rows[-1]] == 0.0


def test_grading_bounds():
    p = graded_points(0.0, 1.0, 0.01, 0.2, 0.2, 0.3)
    d = np.diff(p)
    # the first element spans sizes growing from h_a: at most h_a (1 + growth)
    assert d[0] <= 0.01 * 1.3 and d.max() <= 0.2 + 1e-12
    assert np.all(d[1:] / d[:-1] <= 1.3 + 0.05)  # growth bounded (+ rounding)


def test_skin_depth_check():
    delta = skin_depth(1000.0, 7e6, 1e-3)
    assert 0.3e-3 < delta < 0.4e-3  # about 0.3 mm for steel
    with pytest.raises(MeshError, match="too coarse for the armature skin depth"):
        build_mesh(EcoreGeometry(), MeshSpec(h_skin=5e-4), delta)
    build_mesh(EcoreGeometry(), MeshSpec(h_skin=1e-4), delta)  # fine enough: accepted
    assert math.isinf(skin_depth(1000.0, 0.0))


def test_meshio_export_roundtrip(tmp_path):
    import meshio

    tm = build_mesh(EcoreGeometry(), MeshSpec(h_core=3e-3, h_air=2e-2, h_skin=3e-4))
    path = tmp_path / "mesh.vtu"
    to_meshio(tm).write(path)
    back = meshio.read(path)
    assert np.array_equal(back.cell_data["region"][0], tm.region)
    assert back.points.shape[0] == tm.mesh.p.shape[1]


def test_topology_independent_of_opening():
    # only the gap-band rows move with x: needed for virtual work and for motion
    a = build_mesh(EcoreGeometry(x=0.0), MeshSpec(h_core=2e-3, h_air=1e-2, h_skin=2e-4))
    b = build_mesh(EcoreGeometry(x=1e-3), MeshSpec(h_core=2e-3, h_air=1e-2, h_skin=2e-4))
    assert np.array_equal(a.mesh.t, b.mesh.t) and np.array_equal(a.region, b.region)
    assert np.array_equal(a.xs, b.xs)
