import os

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")


@pytest.fixture(autouse=True)
def _numpy_state_unchanged():
    """Global numpy settings must be left as they were by every test."""
    before = np.geterr(), np.get_printoptions()
    yield
    assert (np.geterr(), np.get_printoptions()) == before


@pytest.fixture
def cli(tmp_path, capsys):
    """Run ``selfsense`` in-process; returns (exit code, stdout, stderr)."""
    from cosim.cli import main

    def run(*argv):
        code = main([str(a) for a in argv])
        out = capsys.readouterr()
        return code, out.out, out.err

    return run


@pytest.fixture(autouse=True)
def _figure_layout_guard(monkeypatch):
    """Every reproducible figure a test writes (``write_figure``, also through
    ``selfsense reproduce`` in-process) must have no label, tick label or title that
    overlaps another panel."""
    from cosim.gallery import figure

    save = figure.save_figure

    def checked(fig, path, *args, **kwargs):
        problems = figure.layout_problems(fig)
        assert problems == [], f"{path}: {problems}"
        return save(fig, path, *args, **kwargs)

    monkeypatch.setattr(figure, "save_figure", checked)


@pytest.fixture
def written_figure(tmp_path):
    """Write a FigureData as CSV + PNG and check the CSV contract; returns the CSV rows.

    The contract: a ``series`` column naming each legend entry, the x-axis column, one
    column per quantity, one row per point of every curve, finite numbers (the layout of
    its plot is checked by :func:`_figure_layout_guard`).
    """
    import csv

    from cosim.gallery.figure import write_figure

    def check(data):
        csv_path, png_path = write_figure(data, tmp_path)
        assert png_path.stat().st_size > 1000
        with open(csv_path) as fh:
            rows = list(csv.reader(fh))
        assert rows[0][:2] == ["series", data.x_name]
        assert {r[0] for r in rows[1:]} == {c.series for c in data.curves}
        assert len(rows) - 1 == sum(len(c.x) for c in data.curves)
        assert all(np.isfinite(float(v)) for r in rows[1:] for v in r[1:] if v != "")
        return rows

    return check


REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture
def separation_1100():
    """``--set`` overrides of ``data/scenarios/activation_capacitor.toml`` for the lumped
    16 N separation from contact through 1100 ohm (the coil with the FEM's stand-by
    inductance, no detector, no activation): without a suppression element V_sens falls
    to -13.8 V; with one (``circuit.suppression``) a 3 V clamp."""
    return [
        "coil.N=870",
        "coil.A_eq=0.0016",
        "coil.l=6.08e-5",
        "coil.x0=1.26e-5",
        "coil.R_c=54.5",
        "coil.m=1.6",
        "detector.method=none",
        "load.F=16.0",
        "load.t_start=0.005",
        "run.stop_time=0.06",
        "run.output_interval=2e-4",
        "circuit.activation=none",
        "circuit.Z_x=1100.0",
        "circuit.V_sup=12.0",
        "circuit.V_clamp=3.0",
    ]
