import pytest

from fmus.build import build_all


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    """All model FMUs, built once per session into a temporary folder."""
    out = tmp_path_factory.mktemp("fmus")
    build_all(out)
    return out
