"""``selfsense reproduce FIGURE --engine fmu``: a Part I figure from the arm FMUs agrees
with the same figure from the Python reference."""

import numpy as np

from cosim.gallery.arm import use_engine


def test_figure_4_1_from_either_engine(cli, tmp_path):
    try:
        code, out, err = cli(
            "reproduce",
            "4.1",
            "--fast",
            "--engine",
            "fmu",
            "--fmus",
            tmp_path / "fmus",
            "--out",
            tmp_path / "fmu",
        )
        assert code == 0, err
    finally:
        use_engine("python")  # the engine is process-wide: leave the default for other tests
    code, _, err = cli("reproduce", "4.1", "--fast", "--out", tmp_path / "py")
    assert code == 0, err
    a = np.genfromtxt(tmp_path / "fmu" / "fig_4_1.csv", delimiter=",", names=True)
    b = np.genfromtxt(tmp_path / "py" / "fig_4_1.csv", delimiter=",", names=True)
    assert a.dtype.names == b.dtype.names
    for k in a.dtype.names[1:]:  # after the series label
        # speed (m/s, peak 0.3): second-order coupling at H = 0.5 ms (the fast output
        # interval / 4), measured 1.8e-6 m/s
        assert np.allclose(a[k], b[k], rtol=0, atol=5e-6, equal_nan=True), k
