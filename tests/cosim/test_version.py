"""``selfsense --version`` prints the installed distribution's version."""

import importlib.metadata
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_version_prints_the_installed_version_and_exits_0(capsys):
    from cosim.cli import main

    with pytest.raises(SystemExit) as exc:  # argparse's version action exits
        main(["--version"])
    assert exc.value.code == 0
    out = capsys.readouterr().out.strip()
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert out == f"selfsense {importlib.metadata.version('selfsense')}"
    assert out == f"selfsense {project['version']}"  # the install is of this tree
