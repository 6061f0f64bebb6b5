"""Fresh runs against the stored reference CSVs, and the readmes against the specs."""

import numpy as np
import pytest

from fmus.build import MODELS
from fmus.references import read_reference, reference_run
from fmus.spec import MODELS_DIR, load_spec


@pytest.mark.parametrize("name", MODELS)
def test_reference_csv_is_reproduced(fmu_paths, name):
    t_ref, ref = read_reference(name)
    t, got = reference_run(name, fmu_paths[name])
    assert np.allclose(t, t_ref, rtol=0, atol=1e-12)
    for k, col in ref.items():
        # band: 1e-9 of the signal's range (the CSV keeps 12 significant digits)
        band = 1e-9 * max(np.ptp(col), np.max(np.abs(col)), 1e-300)
        assert np.max(np.abs(got[k] - col)) <= band, k


@pytest.mark.parametrize("name", MODELS)
def test_readme_lists_every_variable(name):
    text = (MODELS_DIR / name / "README.md").read_text()
    for v in load_spec(name).variables:
        assert f"`{v.name.split('[')[0]}" in text, v.name
