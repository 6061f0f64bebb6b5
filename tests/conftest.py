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


REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
