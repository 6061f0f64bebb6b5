"""The README opens with the two set-up commands, and .ci/run runs the second verbatim
(its install, then the linters, then its test step), with every optional extra."""

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TEST_STEP = " && python -m pytest"


def _commands():
    text = (ROOT / "README.md").read_text()
    block = text.split("```sh\n", 1)[1].split("```", 1)[0]
    return [line for line in block.splitlines() if line.strip()]


def test_readme_opens_with_demo_and_test_commands():
    demo, tests = _commands()[:2]
    assert demo.endswith("selfsense demo") and "pip install -e . " in demo
    assert tests.endswith(TEST_STEP) and "pip install -e '.[" in tests


def test_the_test_command_installs_every_optional_extra():
    # the whole suite needs every extra (the sweep tests run Dask, the checks ruff/mypy)
    extras = set(re.search(r"pip install -e '\.\[([^\]]*)\]'", _commands()[1])[1].split(","))
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert extras == set(project["optional-dependencies"])


def test_ci_runs_the_readme_test_command_after_the_linters():
    ci = [line.strip() for line in (ROOT / ".ci" / "run").read_text().splitlines()]
    install = _commands()[1].removesuffix(TEST_STEP)
    steps = [
        ci.index(install),
        ci.index("ruff check ."),
        ci.index("mypy"),
        ci.index(TEST_STEP.removeprefix(" && ")),
    ]
    assert steps == sorted(steps)
