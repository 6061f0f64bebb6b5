"""The examples in the fmus library's docstrings run as tests."""

import doctest
import importlib

import pytest

MODULES = [
    "fmus",
    "fmus.spec",
    "fmus.generate",
    "fmus.build",
    "fmus.errors",
    "fmus.references",
    "fmus.parameters",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
