"""The docstring examples of the fem package double as tests."""

import doctest
import importlib
import pkgutil

import pytest

import fem

MODULES = [f"fem.{m.name}" for m in pkgutil.iter_modules(fem.__path__)]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    mod = importlib.import_module(name)
    failed, _ = doctest.testmod(mod, optionflags=doctest.ELLIPSIS)
    assert failed == 0


def test_fem_never_imports_cosim():
    import subprocess
    import sys

    code = (
        "import sys, importlib, pkgutil, fem\n"
        "for m in pkgutil.iter_modules(fem.__path__): importlib.import_module('fem.' + m.name)\n"
        "print(any(k == 'cosim' or k.startswith('cosim.') for k in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_public_functions_document_their_arguments():
    import inspect

    missing = []
    for name in MODULES:
        mod = importlib.import_module(name)
        for attr in getattr(mod, "__all__", []):
            obj = getattr(mod, attr)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            doc = inspect.getdoc(obj) or ""
            if not doc:
                missing.append(f"{name}.{attr}: no docstring")
            elif inspect.isfunction(obj):
                missing += [f"{name}.{attr}({p})" for p in inspect.signature(obj).parameters if p not in doc]
    assert not missing, missing
