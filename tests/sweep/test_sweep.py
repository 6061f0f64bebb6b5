"""Sweeps: the cases, their checks, and Dask (local cluster and an external scheduler)
giving the same table as a plain in-process loop."""

import csv

import pytest

from cosim.sweep import load_sweep, run_sweep
from cosim.thesis_data import DATA

SCEN = DATA / "scenarios" / "activation_direct.toml"


def _sweep(tmp_path, params, combine="grid", extra=""):
    p = tmp_path / "sw.toml"
    p.write_text(
        f'[sweep]\nscenario = "{SCEN}"\ncombine = "{combine}"\n'
        f'outputs = ["t_detect", "x_max", "held"]\n{extra}\n[parameters]\n{params}'
    )
    return p


def _rows(path):
    with open(path) as fh:
        return list(csv.reader(fh))


def test_grid_and_zip_cases(tmp_path):
    sw = load_sweep(_sweep(tmp_path, '"load.F" = [10.0, 20.0]\n"circuit.V_up" = [30.0, 40.0, 50.0]\n'))
    assert len(sw.cases) == 6 and sw.cases[1] == [10.0, 40.0]
    sw = load_sweep(_sweep(tmp_path, '"load.F" = [10.0, 20.0]\n"circuit.V_up" = [30.0, 40.0]\n', "zip"))
    assert sw.cases == [[10.0, 30.0], [20.0, 40.0]]


@pytest.mark.parametrize(
    "params,combine,key",
    [
        ('"coil.bogus" = [1.0]\n', "grid", "parameters.coil.bogus"),
        ('"coil.R_c" = [10.0, -1.0]\n', "grid", "parameters.coil.R_c"),
        ('"load.F" = [1.0]\n"circuit.V_up" = [1.0, 2.0]\n', "zip", "sweep.combine"),
        ('"load.F" = []\n', "grid", "parameters.load.F"),
    ],
)
def test_bad_sweeps_exit_2_naming_the_key(cli, tmp_path, params, combine, key):
    code, _, err = cli("sweep", _sweep(tmp_path, params, combine), "--local", "--out", tmp_path / "o")
    assert code == 2 and key in err and "sw.toml" in err
    assert not (tmp_path / "o" / "sweep.csv").exists()


def test_unknown_output_is_a_user_error(cli, tmp_path):
    p = tmp_path / "sw.toml"
    p.write_text(
        f'[sweep]\nscenario = "{SCEN}"\noutputs = ["x_max", "x_maximum"]\n[parameters]\n"load.F" = [10.0]\n'
    )
    code, _, err = cli("sweep", p, "--local", "--out", tmp_path / "o")
    assert code == 2 and "sweep.outputs" in err and "x_maximum" in err and "x_max" in err


def test_a_failing_case_is_tabulated_and_the_others_run(cli, tmp_path):
    """The second case's coil FMU fails (1e9 N): the sweep still writes every case, the
    failure with its reason in the ``error`` column, and exits 1."""
    p = tmp_path / "sw.toml"
    p.write_text(
        f'[sweep]\nscenario = "{DATA / "scenarios" / "ul1034_35in.toml"}"\nengine = "cosim"\n'
        'outputs = ["x_max", "held"]\n[parameters]\n"load.kind" = ["step"]\n'
        '"load.F" = [16.0, 1e9]\n'
    )
    code, out, err = cli("sweep", p, "--local", "--out", tmp_path / "o", "--fmus", tmp_path / "fmus")
    rows = _rows(tmp_path / "o" / "sweep.csv")
    assert code == 1 and "case 1 failed" in err and "coil FMU" in err
    assert rows[1][-1] == "" and rows[1][-2] == "True"
    assert rows[2][-3:-1] == ["", ""] and "coil FMU" in rows[2][-1]


def test_dask_local_cluster_matches_in_process_loop(tmp_path):
    sw = load_sweep(
        _sweep(tmp_path, '"load.F" = [10.0, 40.0]\n"circuit.V_up" = [40.0]\n', extra="write_runs = true")
    )
    a = _rows(run_sweep(sw, tmp_path / "local", local=True))
    b = _rows(run_sweep(sw, tmp_path / "dask", workers=2))
    # same cases and outcomes; numbers agree to 1e-9 (another process may sum in another order)
    assert a[0] == b[0] and [r[-2:] for r in a] == [r[-2:] for r in b]
    for ra, rb in zip(a[1:], b[1:]):
        assert [float(v) for v in ra[:-2]] == pytest.approx([float(v) for v in rb[:-2]], rel=1e-9)
    assert a[0] == ["case", "load.F", "circuit.V_up", "t_detect", "x_max", "held", "error"]
    assert [r[-2:] for r in a[1:]] == [["True", ""], ["False", ""]]  # 10 N held, 40 N not (fig 5.26)
    assert (tmp_path / "dask" / "case_0001" / "results.csv").is_file()


def test_external_scheduler(tmp_path, cli):
    from dask.distributed import LocalCluster

    sw = _sweep(tmp_path, '"load.F" = [10.0]\n')
    with LocalCluster(
        n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=40
    ) as cluster:
        code, out, err = cli("sweep", sw, "--scheduler", cluster.scheduler_address, "--out", tmp_path / "ext")
    assert code == 0, err
    assert len(_rows(tmp_path / "ext" / "sweep.csv")) == 2


def test_unreachable_scheduler_is_a_user_error(cli, tmp_path):
    code, _, err = cli(
        "sweep",
        _sweep(tmp_path, '"load.F" = [10.0]\n'),
        "--scheduler",
        "tcp://127.0.0.1:9",
        "--out",
        tmp_path / "o",
    )
    assert code == 2 and "tcp://127.0.0.1:9" in err


def test_cosim_engine_agrees_with_reference(tmp_path, cli):
    # the same two cases on both engines: same outcome, x_max within 0.5 % (docs/cosim.md)
    params = '"load.F" = [10.0, 40.0]\n'
    ref = _sweep(tmp_path, params)
    cos = tmp_path / "cos.toml"
    cos.write_text(ref.read_text().replace('combine = "grid"', 'combine = "grid"\nengine = "cosim"'))
    code, _, err = cli("sweep", ref, "--local", "--out", tmp_path / "r")
    assert code == 0, err
    code, _, err = cli("sweep", cos, "--out", tmp_path / "c", "--fmus", tmp_path / "fmus")
    assert code == 0, err
    a, b = _rows(tmp_path / "r" / "sweep.csv"), _rows(tmp_path / "c" / "sweep.csv")
    assert [r[-1] for r in a] == [r[-1] for r in b]
    for ra, rb in zip(a[1:], b[1:]):
        assert float(rb[3]) == pytest.approx(float(ra[3]), rel=5e-3)


def test_sweep_without_dask_says_how_to_install_it(cli, tmp_path, monkeypatch):
    # Dask is the optional extra [sweep]: hide it as if it were not installed.
    import sys

    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    sw = _sweep(tmp_path, '"load.F" = [10.0]\n')
    code, _, err = cli("sweep", sw, "--out", tmp_path / "o")
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and "pip install 'selfsense[sweep]'" in lines[0]
    code, _, _ = cli("sweep", sw, "--local", "--out", tmp_path / "o")  # --local needs no Dask
    assert code == 0 and (tmp_path / "o" / "sweep.csv").is_file()
