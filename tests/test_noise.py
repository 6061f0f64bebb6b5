import csv
from pathlib import Path

import numpy as np

from cosim.lumped.noise import normal, normals, uniform

DATA = Path(__file__).parent / "data" / "noise_vectors.csv"


def test_shared_vectors_unchanged():
    # The C detector FMU is checked against the same file: a change here breaks both.
    with open(DATA) as fh:
        for row in csv.DictReader(fh):
            assert normal(int(row["seed"]), int(row["k"])) == float(row["n"])


def test_statistics():
    # 1e5 samples: standard error of the mean 3.2e-3, of the std about 2.2e-3; 5 sigma.
    x = normals(3, 0, 100_000)
    assert abs(x.mean()) < 0.016
    assert abs(x.std() - 1.0) < 0.011
    # fraction beyond 2 sigma: 0.0455, binomial sd 6.6e-4
    assert abs(np.mean(np.abs(x) > 2) - 0.0455) < 0.0035


def test_uniform_open_interval_and_streams_differ():
    us = [uniform(0, k, j) for k in range(1000) for j in (0, 1)]
    assert 0.0 < min(us) and max(us) < 1.0
    assert normals(1, 0, 10).tolist() != normals(2, 0, 10).tolist()
