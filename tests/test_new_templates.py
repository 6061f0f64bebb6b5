"""`selfsense new`: commented templates that load back as the defaults; docs/fem-cases.md
in step with the FEM case schema."""

import pytest

from cosim.fem_case import FEM_SPEC, load_case
from cosim.scenario import SCENARIO_SPEC, load_scenario
from cosim.schema import check


def _defaults(spec):
    return check({}, spec, "defaults")


def test_scenario_template_loads_as_the_defaults(cli, tmp_path):
    code, out, _ = cli("new", "scenario", tmp_path / "mine")
    assert code == 0 and (tmp_path / "mine.toml").is_file()
    assert load_scenario(tmp_path / "mine.toml") == load_scenario_defaults(tmp_path)


def load_scenario_defaults(tmp_path):
    empty = tmp_path / "empty.toml"
    empty.write_text("")
    return load_scenario(empty)


def test_fem_case_template_loads_as_the_defaults(cli, tmp_path):
    assert cli("new", "fem-case", tmp_path / "case.toml")[0] == 0
    empty = tmp_path / "empty.toml"
    empty.write_text("")  # an empty case is valid: its defaults agree
    a, b = load_case(tmp_path / "case.toml"), load_case(empty)
    assert {k: v for k, v in a.items() if k != "_file"} == {k: v for k, v in b.items() if k != "_file"}


def test_sweep_template_loads(cli, tmp_path):
    from cosim.sweep import load_sweep

    assert cli("new", "sweep", tmp_path / "sw.toml")[0] == 0
    sw = load_sweep(tmp_path / "sw.toml")
    assert sw.keys == ["circuit.V_up"] and len(sw.cases) == 2


def test_every_key_is_documented_in_the_template(cli, tmp_path):
    assert cli("new", "scenario", tmp_path / "s.toml")[0] == 0
    text = (tmp_path / "s.toml").read_text()
    for sec, keys in SCENARIO_SPEC.items():
        for k in keys:
            assert f"\n{k} = " in text or f"\n# {k} = " in text, f"{sec}.{k}"


def test_an_existing_file_is_never_overwritten(cli, tmp_path):
    f = tmp_path / "s.toml"
    f.write_text("mine")
    code, _, err = cli("new", "scenario", f)
    assert code == 2 and "exists already" in err and f.read_text() == "mine"


def test_docs_fem_cases_in_step_with_the_spec():
    from cosim.docs_fem_cases import PATH, render

    assert PATH.read_text() == render(), "run: python -m cosim.docs_fem_cases"
    for sec in ("geometry", "materials", "mesh"):
        assert f"### [{sec}]" in render()


@pytest.mark.parametrize("spec", [SCENARIO_SPEC, FEM_SPEC])
def test_defaults_check(spec):
    assert _defaults(spec)
