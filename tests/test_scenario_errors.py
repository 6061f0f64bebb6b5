"""Bad scenario input: exit code 2 and one line naming file, key, value and the range."""

import pytest

GOOD = """
[coil]
R_c = 54.5
[load]
kind = "step"
F = 20.0
"""


def _write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize(
    "text,key,value,allowed",
    [
        ("[coil]\nR_x = 1.0\n", "coil.R_x", "1.0", "did you mean coil.R_c?"),
        ("[coil]\nR_c = -5.0\n", "coil.R_c", "-5.0", "a number > 0 (Ohm)"),
        ("[coil]\nN = 0\n", "coil.N", "0", "a number > 0"),
        ('[circuit]\nV_sup = "twelve"\n', "circuit.V_sup", "'twelve'", "a number > 0 (V)"),
        (
            '[load]\nkind = "table"\nfile = "nope.csv"\n',
            "load.file",
            "'nope.csv'",
            "the path of an existing file",
        ),
        ("[detector]\nM = 0\n", "detector.M", "0", "an integer >= 1"),
        ("[nonsense]\na = 1\n", "nonsense", "'[section]'", "one of the sections"),
        ('[circuit]\nactivation = "magic"\n', "circuit.activation", "'magic'", "one of 'none', 'direct'"),
    ],
)
def test_bad_input_exits_2_with_one_line(cli, tmp_path, text, key, value, allowed):
    path = _write(tmp_path, text)
    code, out, err = cli("reference", path, "--out", tmp_path / "out")
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert str(path) in lines[0] and key in lines[0] and value in lines[0] and allowed in lines[0]
    assert not (tmp_path / "out").exists()  # nothing written for a rejected scenario


def test_missing_scenario_file(cli, tmp_path):
    code, _, err = cli("reference", tmp_path / "absent.toml")
    assert code == 2 and "absent.toml" in err and "no such file" in err


def test_bad_override_names_set(cli, tmp_path):
    path = _write(tmp_path, GOOD)
    code, _, err = cli("reference", path, "--set", "coil.R_c=-1")
    assert code == 2 and "--set" in err and "coil.R_c" in err and "> 0" in err
    code, _, err = cli("reference", path, "--set", "coil.bogus=1")
    assert code == 2 and "coil.bogus" in err


def test_malformed_toml_and_bad_table(cli, tmp_path):
    code, _, err = cli("reference", _write(tmp_path, "[coil\nR_c = 1"))
    assert code == 2 and "not valid TOML" in err
    csv = tmp_path / "f.csv"
    csv.write_text("t,F\n0,1\n")
    code, _, err = cli("reference", _write(tmp_path, f'[load]\nkind = "table"\nfile = "{csv}"\n', "t.toml"))
    assert code == 2 and "time,F_ex" in err


def test_good_scenario_runs_and_writes_files(cli, tmp_path):
    path = _write(tmp_path, GOOD + "[run]\nstop_time = 0.03\n")
    code, out, err = cli("reference", path, "--out", tmp_path / "o", "--no-plot")
    assert code == 0, err
    assert (tmp_path / "o" / "results.csv").read_text().startswith("time,i,V_sens")
    assert "x_max" in (tmp_path / "o" / "summary.json").read_text()
    assert not list((tmp_path / "o").glob("*.part"))


def test_docs_scenarios_in_step_with_the_spec():
    from cosim.docs_scenarios import PATH, render

    assert PATH.read_text() == render(), "run: python -m cosim.docs_scenarios"


def test_every_shipped_scenario_loads():
    from cosim.scenario import load_scenario
    from cosim.thesis_data import DATA

    paths = sorted((DATA / "scenarios").glob("*.toml"))
    assert len(paths) >= 7
    for p in paths:
        load_scenario(p)


@pytest.mark.parametrize(
    "text, found",
    [
        ("time,F_ex\n", "at least 2 data rows"),  # header only
        ("time,F_ex\n0,1\n0.01,x\n", "row 3"),  # not a number
        ("time,F_ex\n0,1\n0.02,2\n0.01,3\n", "row 4 has time 0.01 after 0.02"),  # decreasing
        ("time,F_ex\n0,1\n0.01,nan\n", "finite numbers on row 3"),
        ("time,F_ex\n0,1\n0.01,2,3\n", "row 3"),  # three columns
    ],
)
def test_bad_load_tables_are_located_by_row(cli, tmp_path, text, found):
    csv = tmp_path / "f.csv"
    csv.write_text(text)
    code, _, err = cli("reference", _write(tmp_path, f'[load]\nkind = "table"\nfile = "{csv}"\n', "t.toml"))
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2 and len(lines) == 1 and found in lines[0] and "load.file" in lines[0]
    assert "numpy" not in err.lower() and "Warning" not in err


def test_spreadsheet_export_with_bom_and_crlf_runs(cli, tmp_path):
    csv = tmp_path / "f.csv"
    csv.write_bytes(b"\xef\xbb\xbftime,F_ex\r\n0,0\r\n0.01,0\r\n0.02,40\r\n")
    path = _write(tmp_path, f'[load]\nkind = "table"\nfile = "{csv}"\n[run]\nstop_time = 0.03\n', "t.toml")
    code, _, err = cli("reference", path, "--out", tmp_path / "o", "--no-plot")
    assert code == 0, err


def test_misspelt_key_suggests_and_stays_short(cli, tmp_path):
    code, _, err = cli("reference", _write(tmp_path, GOOD), "--set", "coil.Rc=54")
    assert code == 2 and "did you mean coil.R_c?" in err and len(err) < 300
    assert "circuit." not in err and "detector." not in err  # only the section's keys


def test_stop_time_below_the_output_interval_names_stop_time(cli, tmp_path):
    code, _, err = cli("reference", _write(tmp_path, GOOD), "--set", "run.stop_time=1e-9")
    assert code == 2 and "run.stop_time = 1e-09" in err


def test_help_text_has_no_double_backticks(capsys):
    from cosim.cli import build_parser

    parser = build_parser()
    for name in ("run", "reference", "sweep", "reproduce"):
        with pytest.raises(SystemExit):
            parser.parse_args([name, "--help"])
        assert "``" not in capsys.readouterr().out


@pytest.mark.parametrize(
    "over, key",
    [
        (["run.stop_time=1e5"], "run.max_rows"),  # 1e9 rows: 200 GB before
        (["run.stop_time=1e4", "run.output_interval=1"], "run.max_steps"),  # 1e8 steps of 0.1 ms
    ],
)
def test_absurd_sizes_are_refused_naming_the_limit(cli, tmp_path, over, key):
    args = [a for o in over for a in ("--set", o)]
    for cmd in ("reference", "run"):
        code, _, err = cli(cmd, _write(tmp_path, GOOD), *args, "--out", tmp_path / cmd)
        assert code == 2 and key in err and "run.stop_time" in err, err


def test_a_raised_limit_is_accepted(tmp_path):
    from cosim.scenario import load_scenario

    sc = load_scenario(_write(tmp_path, GOOD), ["run.stop_time=300", "run.max_rows=4000000"])
    assert sc["run"]["max_rows"] == 4_000_000
