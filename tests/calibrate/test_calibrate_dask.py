"""``selfsense calibrate CASE.toml`` on Dask: the table in blocks of openings and the
training transient as tasks give the in-process table and cells exactly."""

import re
import time
from pathlib import Path

import numpy as np
import pytest

from cosim.calibrate_case import calibrate_case

CASE = str(Path(__file__).resolve().parents[2] / "data/fem/cases/default.toml")
OVER = ["mesh.h_core=2e-3", "mesh.h_air=1.6e-2", "run.stop_time=0.01", "run.output_interval=5e-4"]


def test_calibrate_on_dask_equals_in_process(tmp_path):
    grid = dict(openings=[0.0, 1e-4, 5e-4, 1e-3], currents=[0.0, 0.05, 0.2], max_cells=2)
    fa, fb, lines = [], [], []

    def log(line):  # the estimate, with the progress so far and the time it came
        lines.append((line, len(fa), time.perf_counter()))

    a = calibrate_case(CASE, str(tmp_path / "a.toml"), OVER, progress=fa.append, log=log, **grid)
    end = time.perf_counter()
    dask = {"scheduler": None, "workers": 2}
    b = calibrate_case(CASE, str(tmp_path / "b.toml"), OVER, dask=dask, progress=fb.append, **grid)
    # the estimate before any FEM work (no progress yet), with the job's size
    m = re.match(
        r"calibrate: 4 x 2 static solves, 20 training steps, fits of 0..2 cells; about ([\d.e+-]+) s",
        lines[0][0],
    )
    assert m and lines[0][1] == 0, lines
    # ... and within 3x of the wall time after it: each part's cost model (step costs,
    # evaluations per cell: 95-430 counted against 130 assumed) is a measured mean whose
    # spread, with the loaded machine's, stays within 2x; a part left out (the fits, the
    # meshes of the table) takes it out of 3x
    wall = end - lines[0][2]
    assert wall / 3 <= float(m.group(1)) <= 3 * wall, (m.group(1), wall)
    # progress: rising fractions of the FEM work up to 1 in both (the table's openings and
    # the training steps in this process; the 3 finished tasks on Dask)
    for f in (fa, fb):
        assert f and np.all(np.diff(f) >= 0) and 0 < f[0] and f[-1] == pytest.approx(1.0)
    assert len(fb) == 3 and len(fa) > 3
    # two blocks of two openings on two workers, joined in order: the same CSV, byte for byte
    assert a.table.read_bytes() == b.table.read_bytes()
    assert a.n_cells == b.n_cells and a.residuals == b.residuals
    assert np.array_equal(a.fit.R_e, b.fit.R_e) and np.array_equal(a.fit.G_e, b.fit.G_e)
    body = lambda p: p.read_text().replace(p.stem + ".table.csv", "T")  # noqa: E731  (file names differ)
    assert body(a.path) == body(b.path)
