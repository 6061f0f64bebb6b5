import pytest

from fmus.build import build_all


@pytest.fixture(scope="session")
def fmu_paths(tmp_path_factory):
    """All model FMUs, built once per test session into a temporary folder."""
    return build_all(tmp_path_factory.mktemp("fmus"))
