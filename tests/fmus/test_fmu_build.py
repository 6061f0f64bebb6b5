"""Building: the CLI, the source-hash cache, the FMU contents, spec and generator checks."""

import zipfile

import numpy as np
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
    monkeypatch.setattr(
        b, "_input_hash", lambda name, extra, *version: real(name, extra, *version) + "changed"
    )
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
    p.write_text(
        '[model]\nname = "x"\n[[variables]]\nname = "a"\ncausality = "parameter"\nstart = -1.0\nmin = 0.0\n'
    )
    with pytest.raises(SpecError, match="variable a: start -1.0 outside"):
        load_spec(p)
    p.write_text('[model]\nname = "x"\n[[variables]]\nname = "a"\ncausality = "output"\ndepends = ["b"]\n')
    with pytest.raises(SpecError, match="not an input"):
        load_spec(p)
    for bad in (
        'causality = "output"\nscenario = "coil.a"',
        'causality = "parameter"\nstart = 1.0\nscenario = "a"',
    ):
        p.write_text(f'[model]\nname = "x"\n[[variables]]\nname = "a"\n{bad}\n')
        with pytest.raises(SpecError, match="variable a: scenario = .* needs a scalar parameter"):
            load_spec(p)


def test_plain_c_master_runs_every_fmu(fmu_paths, tmp_path):
    # benchmarks/fmus_master.c: dlopen + dlsym of the fmi2 functions, no FMPy involved
    import subprocess
    from pathlib import Path

    from fmpy import extract, read_model_description

    from fmus.build import CFLAGS, RUNTIME_DIR, compiler

    exe = tmp_path / "master"
    src = Path(__file__).parents[2] / "benchmarks" / "fmus_master.c"
    subprocess.run(
        [compiler(), *CFLAGS, "-D_GNU_SOURCE", f"-I{RUNTIME_DIR}", str(src), "-o", str(exe), "-ldl"],
        check=True,
    )
    for name, path in fmu_paths.items():
        unzip = Path(extract(str(path)))
        md = read_model_description(str(path))
        res = subprocess.run(
            [
                str(exe),
                str(unzip / "binaries" / "linux64" / f"{name}.so"),
                md.guid,
                (unzip / "resources").as_uri(),
                "100",
                "1e-4",
            ],
            capture_output=True,
            text=True,
        )
        assert res.returncode == 0, res.stderr
        ns_step, ns_state, cpu_step = map(float, res.stdout.split())  # wall, wall, CPU
        assert ns_step > 0 and ns_state > 0 and cpu_step > 0


@pytest.mark.skipif(__import__("shutil").which("cmake") is None, reason="needs cmake")
def test_build_without_a_compiler_goes_through_fmpy_cmake(tmp_path):
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu

    p = build_fmu("circuit", tmp_path, cc="")  # "" = no compiler: fmpy.build (CMake) from sources/
    assert validate_fmu(str(p)) == []
    res = simulate_fmu(str(p), stop_time=1e-3, step_size=1e-4, start_values={"V_sup": 11.0})
    assert res["V_th"][-1] == 11.0


@pytest.mark.parametrize("name", MODELS)
def test_sources_in_the_fmu_build_alone_with_a_plain_c_compiler(fmu_paths, tmp_path, name):
    # what a user does on another platform: unzip, compile sources/ with no build system
    # and no flags of ours, put the library under binaries/, run it with FMPy
    import shutil
    import subprocess

    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu

    from fmus.build import compiler, platform_dir

    cc = shutil.which("cc") or compiler()
    if cc is None:
        pytest.skip("needs a C compiler")
    root = tmp_path / "fmu"
    with zipfile.ZipFile(fmu_paths[name]) as zf:
        zf.extractall(root)
    shutil.rmtree(root / "binaries")
    plat, ext = platform_dir()
    (root / "binaries" / plat).mkdir(parents=True)
    src = sorted(str(p) for p in (root / "sources").glob("*.c"))
    assert len(src) == 4  # runtime.c, noise.c, ode.c and the model's own
    res = subprocess.run(
        [cc, "-shared", "-fPIC", "-o", str(root / "binaries" / plat / f"{name}{ext}"), *src, "-lm"],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    rebuilt = tmp_path / f"{name}.fmu"
    with zipfile.ZipFile(rebuilt, "w") as zf:
        for p in sorted(root.rglob("*")):
            if p.is_file():
                zf.write(p, p.relative_to(root).as_posix())
    assert validate_fmu(str(rebuilt)) == []
    a = simulate_fmu(str(rebuilt), stop_time=0.01)
    b = simulate_fmu(str(fmu_paths[name]), stop_time=0.01)
    for col in b.dtype.names:  # same C, other flags: the same numbers (no -ffast-math either way)
        assert np.allclose(a[col].astype(float), b[col].astype(float), rtol=1e-12, atol=0), col
