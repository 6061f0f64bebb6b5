"""The examples in the application's docstrings run as tests."""

import doctest
import importlib
import pkgutil

import pytest

import cosim

MODULES = sorted(
    m.name
    for m in pkgutil.walk_packages(cosim.__path__, "cosim.")
    if not m.name.startswith("cosim.figures.") and m.name != "cosim.__main__"
)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    mod = importlib.import_module(name)
    result = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0
