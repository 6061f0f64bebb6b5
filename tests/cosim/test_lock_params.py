"""The lumped library's typed parameters and the scenario spec name the same keys, and
the conversion of a checked scenario keeps every value."""

import dataclasses

import pytest

from cosim.lock_params import APPLICATION_ONLY, FOLDED, SECTIONS, lock_params
from cosim.lumped.params import LockParams
from cosim.scenario import SCENARIO_SPEC
from cosim.schema import check
from cosim.thesis_data import DATA


@pytest.mark.parametrize("section", sorted(SECTIONS))
def test_fields_are_the_scenario_keys(section):
    names = {f.name for f in dataclasses.fields(SECTIONS[section])}
    folded = {k.split(".")[1] for k in FOLDED if k.startswith(section + ".")}
    app = {k.split(".")[1] for k in APPLICATION_ONLY if k.startswith(section + ".")}
    # a field no key names, carried by folded keys (coil.law from coil.model, coil.table)
    carried = {v.split(".")[1] for v in FOLDED.values() if v.startswith(section + ".")} - set(
        SCENARIO_SPEC[section]
    )
    assert (names - carried) | folded | app == set(SCENARIO_SPEC[section]), section
    assert not names & folded and not names & app


def test_lock_params_has_one_field_per_section():
    assert {f.name for f in dataclasses.fields(LockParams)} == set(SECTIONS)


def test_params_are_frozen_and_keep_the_values():
    from cosim.scenario import load_scenario

    sc = load_scenario(DATA / "scenarios" / "ul1034_35in.toml", ["coil.m_door=2.0", "detector.sigma=0.02"])
    p = lock_params(sc)
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.circuit.V_up = 1.0
    assert p.coil.m == sc["coil"]["m"] + 2.0
    assert p.detector.sigma == 0.02 and p.detector.theta0 is None  # "learn"
    assert p.circuit.t_trigger is None  # "none"
    for name in SECTIONS:
        sec = getattr(p, name)
        for f in dataclasses.fields(sec):
            if f.name not in ("m", "eddy", "law", "curve", "t_trigger", "theta0", "sigma"):
                assert getattr(sec, f.name) == sc[name][f.name], f"{name}.{f.name}"


def test_a_trigger_time_and_a_calibration_file_are_translated(tmp_path):
    cal = tmp_path / "cal.toml"
    cal.write_text("[eddy]\nR_e = [2e7, 5e7]\nG_e = [3e3, 1e4]\n")
    sc = check(
        {"circuit": {"t_trigger": 0.02}, "coil": {"eddy": "calibration", "calibration": str(cal)}},
        SCENARIO_SPEC,
        "t",
    )
    p = lock_params(sc)
    assert p.circuit.t_trigger == 0.02
    assert p.coil.eddy.R_e.tolist() == [2e7, 5e7] and p.coil.eddy.G_e.tolist() == [3e3, 1e4]
