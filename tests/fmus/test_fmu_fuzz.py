"""Random FMI call sequences against every model in an ASan/UBSan build (fmus/fuzz/fuzz.c).

The driver exits 0 only if no sanitizer finding occurred, every status was valid, no
getter returned a non-finite Real with fmi2OK, every logged message was a non-empty
string without '%' and nothing stayed allocated after freeing every instance and state.
"""

import subprocess

import pytest

from fmus.build import ALL_MODELS as MODELS, build_fuzzer, compiler

pytestmark = pytest.mark.skipif(compiler() is None, reason="needs a C compiler with sanitizers")


@pytest.fixture(scope="session")
def fuzzers(tmp_path_factory):
    out = tmp_path_factory.mktemp("fuzz")
    return {m: build_fuzzer(m, out, sanitize=True) for m in MODELS}


def _run(exe, seed, calls):
    res = subprocess.run(
        [str(exe), str(seed), str(calls)],
        capture_output=True,
        text=True,
        timeout=120,
        env={"ASAN_OPTIONS": "detect_leaks=1:abort_on_error=0", "UBSAN_OPTIONS": "print_stacktrace=1"},
    )
    assert res.returncode == 0, res.stdout + res.stderr[-4000:]
    steps = int(res.stdout.split(",")[-1].split()[0])
    return res.stdout, steps


@pytest.mark.parametrize("model", MODELS)
def test_fuzz_10000_calls(fuzzers, model):
    out, steps = _run(fuzzers[model], 20260101, 10_000)
    assert steps > 1000, out  # the sequence reaches stepping, not only rejected calls


@pytest.mark.slow
@pytest.mark.parametrize("model", MODELS)
def test_fuzz_long(fuzzers, model):
    for seed in (1, 2, 3):
        _run(fuzzers[model], seed, 50_000)
