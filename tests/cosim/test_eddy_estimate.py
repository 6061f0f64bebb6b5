"""The solid-armature eddy cells: the shipped file is what the estimate computes, and the
Foster terms reproduce the slab's exact reluctance u coth(u) where they should."""

import pytest

from cosim.calibration import load_eddy
from cosim.lumped.eddy_estimate import main, slab_cells, slab_reluctance_ratio
from cosim.thesis_data import DATA

FILE = DATA / "calibration" / "solid_armature_estimate.toml"


def test_shipped_file_is_regenerated_text():
    assert FILE.read_text() == main(), "rerun: python -m cosim.lumped.eddy_estimate > " + str(FILE)
    cells, c = load_eddy(FILE), slab_cells()
    assert cells.tau == pytest.approx(c["tau"], rel=1e-5)


def test_foster_terms_match_the_slab_below_the_last_cell():
    c = slab_cells(6)
    # the dropped terms n > 6 add about 2 omega tau_d / (n pi)^2 each to the imaginary part
    # (the loss): at omega = 0.01 / tau_6 the real part agrees to 1e-3, the imaginary part
    # is 10 % low (measured), i.e. the 6 cells underestimate the fast eddy loss
    w = 0.01 / c["tau"][-1]
    exact, fos = slab_reluctance_ratio(1j * w, 6)
    assert fos.real == pytest.approx(exact.real, rel=1e-3)
    assert 0.85 * exact.imag < fos.imag < exact.imag
    # at DC the cells carry no MMF
    e0, f0 = slab_reluctance_ratio(1e-9j, 6)
    assert f0.real == pytest.approx(1.0, abs=1e-9) and e0.real == pytest.approx(1.0, abs=1e-9)
