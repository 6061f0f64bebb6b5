"""Building: the CLI, the source-hash cache, the FMU contents, spec and generator checks."""

import zipfile

import pytest
from fmpy import read_model_description

from fmus.build import MODELS, build_fmu
from fmus.errors import SpecError
from fmus.generate import model_description, vars_header
from fmus.spec import load_spec


def test_cli_builds_then_caches(cli, tmp_path):
    code, out, err = cli("fmus", "build", "--out", tmp_path)
    assert code == 0, err
    assert all(f"{m}" in out for m in MODELS) and out.count("built") == 4
    code, out, _ = cli("fmus", "build", "--out", tmp_path)
    assert code == 0 and out.count("up to date") == 4
    code, _, err = cli("fmus", "build", "--out", tmp_path, "--only", "nope")
    assert code == 2 and "unknown model 'nope'" in err


def test_rebuild_only_when_sources_change(tmp_path, monkeypatch):
    import fmus.build as b
    p = build_fmu("load", tmp_path)
    mtime = p.stat().st_mtime_ns
    assert build_fmu("load", tmp_path).stat().st_mtime_ns == mtime  # cached
    real = b._input_hash
    monkeypatch.setattr(b, "_input_hash", lambda name, extra: real(name, extra) + "changed")
    assert build_fmu("load", tmp_path).stat().st_mtime_ns != mtime


@pytest.mark.parametrize("name", MODELS)
def test_fmu_contains_sources_binary_and_docs(fmu_paths, name):
    with zipfile.ZipFile(fmu_paths[name]) as zf:
        names = set(zf.namelist())
    for f in ("runtime.c", "runtime.h", "fmi2.h", "noise.c", "ode.c", "vars.h", "model.h", f"{name}.c"):
        assert f"sources/{f}" in names
    assert f"binaries/linux64/{name}.so" in names
    assert "documentation/README.md" in names and "modelDescription.xml" in names
    md = read_model_description(str(fmu_paths[name]))
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    if name == "load":
        assert "resources/example_table.csv" in names


@pytest.mark.parametrize("name", MODELS)
def test_header_and_xml_agree(name):
    spec = load_spec(name)
    xml, hdr = model_description(spec), vars_header(spec)
    for v in spec.variables:
        assert f"{v.c_name} = {v.vr}," in hdr
        assert f'name="{v.name}" valueReference="{v.vr}"' in xml
    assert spec.guid in xml and spec.guid in hdr


def test_spec_errors_name_the_variable(tmp_path):
    p = tmp_path / "model.toml"
    p.write_text('[model]\nname = "x"\n[[variables]]\nname = "a"\ncausality = "parameter"\n')
    with pytest.raises(SpecError, match="variable a: a parameter needs a start value"):
        load_spec(p)
    p.write_text('[model]\nname = "x"\n[[variables]]\nname = "a"\ncausality = "parameter"\nstart = -1.0\n'
                 'min = 0.0\n')
    with pytest.raises(SpecError, match="variable a: start -1.0 outside"):
        load_spec(p)
    p.write_text('[model]\nname = "x"\n[[variables]]\nname = "a"\ncausality = "output"\ndepends = ["b"]\n')
    with pytest.raises(SpecError, match="not an input"):
        load_spec(p)
