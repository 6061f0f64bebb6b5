"""One parameter spec for both engines: every scenario key an FMU carries has the FMU's
range and default, and ``selfsense reference`` and ``selfsense run`` take and refuse the
same values (exit 2, one line naming the key, the value and the range)."""

import math

import pytest

from cosim.fmu_keys import fmu_variables, max_eddy_cells
from cosim.lumped import loads
from cosim.scenario import SCENARIO_SPEC
from cosim.schema import check
from cosim.thesis_data import DATA
from fmus.parameters import fmu_parameters
from fmus.spec import load_spec

UL = DATA / "scenarios" / "ul1034_35in.toml"
MODELS = ("coil", "circuit", "detector", "load")

# FMU parameters no scenario key reaches: the FMU's own initial state and solver
# tolerance (the master starts from the scenario's run.initial), and the inline table
# (the application passes load.file instead).
FMU_ONLY = {("coil", "x_start"), ("coil", "v_start"), ("coil", "rtol"), ("load", "table")}


def _defaults():
    return check({}, SCENARIO_SPEC, "defaults")


def test_every_fmu_backed_key_has_the_fmu_range_and_default():
    mapped = fmu_variables()
    assert len(mapped) >= 40  # every one-to-one key of the four FMUs
    for name, (_model, v) in mapped.items():
        sec, key = name.split(".")
        k = SCENARIO_SPEC[sec][key]
        if v.codes is not None:
            assert k.kind == "str" and set(k.choices) == set(v.codes), name
            assert v.codes[k.default] == v.start, name
            continue
        assert k.kind == {"Real": "float", "Integer": "int"}[v.type], name
        assert (k.lo, k.lo_open, k.hi, k.hi_open) == (v.min, v.min_open, v.max, v.max_open), name
        # an application word ("learn") stands for an FMU Boolean: checked below
        assert k.default == v.start or k.default in k.words, name


def test_default_scenario_gives_the_fmu_start_values():
    # the translations (codes, "learn", t_trigger "none", seed, moving mass) of the
    # default scenario land on the FMUs' own start values: both defaults are one lock
    params = fmu_parameters(_defaults())
    for model in MODELS:
        spec = load_spec(model)
        for name, value in params[model].items():
            start = spec.by_name(name).start
            if (model, name) == ("circuit", "L_0"):
                # computed N^2 mu0 A_eq / l = 24.913 H; the spec's start keeps 3 digits
                assert value == pytest.approx(start, rel=1e-3)
            else:
                assert value == start, f"{model}.{name}"


def test_every_fmu_parameter_is_reached_by_the_scenario():
    sc = _defaults()
    sc["detector"].update(theta0=2.8, sigma=0.01)  # numbers instead of "learn"
    sc["load"]["file"] = "table.csv"  # a table file instead of none
    sc["coil"].update(model="table", table=str(DATA / "fem" / "tables_linear.csv"))  # table coil
    sc["coil"].update(eddy="curve", eddy_curve="x_eddy.csv")  # an eddy-displacement curve
    n = max_eddy_cells()
    params = fmu_parameters(sc, R_e=[1e7] * n, G_e=[1.0] * n)
    for model in MODELS:
        for v in load_spec(model).variables:
            if v.causality == "parameter" and (model, v.name) not in FMU_ONLY:
                assert v.name in params[model], f"{model}.{v.name} is set by no scenario key"


def test_array_limits_come_from_the_specs():
    det, coil = load_spec("detector"), load_spec("coil")
    assert SCENARIO_SPEC["detector"]["M"].hi == det.by_name("M").max == 8192
    assert SCENARIO_SPEC["detector"]["n_learn"].hi == det.by_name("n_learn").max
    assert max_eddy_cells() == coil.by_name("n_e").max == 8


def test_lumped_ul1034_constants_are_the_load_fmu_defaults():
    # the lumped library's UL 1034 test set-up and the load FMU's start values agree
    # (the FMU keeps 7 significant digits of the buffer constants)
    spec = load_spec("load")
    for name, value in [
        ("pullback", loads.UL_PULLBACK),
        ("ram_mass", loads.UL_RAM_MASS),
        ("cable_length", loads.UL_CABLE),
        ("buffer_n", loads.UL_BUFFER_N),
        ("buffer_k", loads.UL_BUFFER_K),
        ("transfer", loads.UL_TRANSFER),
    ]:
        assert math.isclose(spec.by_name(name).start, value, rel_tol=1e-6), name


def _both(cli, fmu_dir, tmp_path, *sets):
    args = [a for s in sets for a in ("--set", s)]
    ref = cli("reference", UL, "--out", tmp_path / "ref", "--no-plot", *args)
    run = cli("run", UL, "--out", tmp_path / "run", "--fmus", fmu_dir, "--no-plot", *args)
    return ref, run


@pytest.mark.parametrize(
    "sets,key,allowed",
    [
        (["detector.M=10000"], "detector.M = 10000", "an integer >= 1 and <= 8192"),
        (["detector.n_learn=9000"], "detector.n_learn = 9000", "an integer >= 1 and <= 8192"),
        (
            [
                "detector.method=glr",
                "detector.sigma=learn",
                "detector.noise_sigma=0.01",
                "detector.n_learn=1",
            ],
            "detector.n_learn = 1",
            "an integer >= 2 when the GLR learns sigma",
        ),
        (["load.pullback=0"], "load.pullback = 0", "a number > 0 (m)"),
    ],
)
def test_reference_and_run_refuse_the_same_values(cli, fmu_dir, tmp_path, sets, key, allowed):
    (c1, o1, e1), (c2, o2, e2) = _both(cli, fmu_dir, tmp_path, *sets)
    assert c1 == c2 == 2 and o1 == o2 == ""
    assert e1 == e2 and len(e1.strip().splitlines()) == 1
    assert key in e1 and allowed in e1


def test_reference_and_run_take_the_largest_window(cli, fmu_dir, tmp_path):
    # the limit itself is a value both engines run (the GLR of the whole buffer)
    (c1, _, e1), (c2, _, e2) = _both(
        cli, fmu_dir, tmp_path, "detector.M=8192", "detector.n_learn=8192", "run.stop_time=0.02"
    )
    assert c1 == 0 and c2 == 0, e1 + e2


def test_calibration_with_more_cells_than_the_coil_fmu_is_refused_by_both(cli, fmu_dir, tmp_path):
    n = max_eddy_cells() + 1
    cal = tmp_path / "cal.toml"
    cal.write_text(f"[eddy]\nR_e = {[1e7] * n}\nG_e = {[1.0] * n}\n")
    (c1, _, e1), (c2, _, e2) = _both(
        cli, fmu_dir, tmp_path, "coil.eddy=calibration", f"coil.calibration={cal}"
    )
    assert c1 == c2 == 2 and e1 == e2 and len(e1.strip().splitlines()) == 1
    assert "coil.calibration" in e1 and f"at most {n - 1} eddy cells" in e1 and f"it has {n}" in e1
