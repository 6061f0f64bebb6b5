"""The FMU-backed scenario keys, derived from the FMU specs (``fmus/models/*/model.toml``).

One parameter spec drives both engines. Its source is the FMU spec: each FMU parameter
that takes a scenario value names the key (``scenario = "detector.M"``), and the
scenario schema (:data:`cosim.scenario.SCENARIO_SPEC`) takes that key's type, unit,
range (with open or closed bounds), default and doc from the variable. Only the
application's own keys (``run.stop_time``, ``coil.eddy``, ``circuit.t_trigger`` ...) and
its words (``"learn"``) are written by hand in :mod:`cosim.scenario`.

Why this direction: the FMU spec is the stricter contract. Its limits are real (the
detector's window is a buffer of ``max`` samples, the coil has ``size`` eddy cells), it
is read by other tools through the generated ``modelDescription.xml``, and :mod:`fmus`
must not import the application. Deriving the scenario keys from it makes the schema
check of ``selfsense reference`` and ``selfsense run``, the XML and ``docs/scenarios.md``
one range per key by construction; the reverse would have the FMU build read the
application.

Translation of a variable into a :class:`~cosim.schema.Key`: ``Real`` -> ``float``,
``Integer`` -> ``int``, ``Integer`` with ``codes`` -> ``str`` with the code words as
choices (the start code as the default word); ``min``/``max`` with ``min_open``/
``max_open`` -> ``lo``/``hi`` with ``lo_open``/``hi_open``; ``start`` -> default; the
unit ``"1"`` -> no unit; ``description`` -> doc.
"""

from __future__ import annotations

from functools import cache
from typing import Any

from fmus.spec import Variable, load_spec

from .schema import Key

__all__ = ["FMU_MODELS", "fmu_key", "fmu_keys", "fmu_variables", "max_eddy_cells"]

#: The lock FMUs whose parameters carry scenario keys.
FMU_MODELS = ("coil", "circuit", "detector", "load")


@cache
def fmu_variables() -> dict[str, tuple[str, Variable]]:
    """Scenario key ``"section.key"`` -> (model, FMU variable) for every mapped parameter."""
    out: dict[str, tuple[str, Variable]] = {}
    for model in FMU_MODELS:
        for v in load_spec(model).variables:
            if v.scenario:
                if v.scenario in out:
                    raise ValueError(
                        f"scenario key {v.scenario} is named by {out[v.scenario][0]}."
                        f"{out[v.scenario][1].name} and {model}.{v.name}"
                    )
                out[v.scenario] = (model, v)
    return out


def fmu_key(v: Variable, **override: Any) -> Key:
    """The :class:`~cosim.schema.Key` of the FMU variable ``v``.

    Parameters
    ----------
    v : fmus.spec.Variable
        A parameter of a model spec.
    **override
        ``default``, ``words`` or ``doc`` where the application encodes a value the FMU
        carries otherwise (``detector.sigma = "learn"`` is the FMU's ``learn_sigma``).

    Returns
    -------
    Key
    """
    if v.codes is not None:
        words = {code: word for word, code in v.codes.items()}
        fields: dict[str, Any] = dict(kind="str", default=words[v.start], choices=tuple(v.codes))
    elif v.type in ("Real", "Integer"):
        kind = {"Real": "float", "Integer": "int"}[v.type]
        fields = dict(kind=kind, default=v.start, lo=v.min, hi=v.max, lo_open=v.min_open, hi_open=v.max_open)
    else:
        raise ValueError(
            f"{v.name} ({v.type}) names scenario key {v.scenario}: only Real and "
            "Integer parameters derive a key; write a Boolean or String key by hand"
        )
    fields.update(unit="" if v.unit in (None, "1") else v.unit, doc=v.description)
    fields.update(override)
    return Key(**fields)


def fmu_keys(section: str, first: str = "", **overrides: dict) -> dict[str, Key]:
    """The FMU-backed keys of one scenario section, in spec order.

    Parameters
    ----------
    section : str
        Scenario section (``"coil"``).
    first : str
        Model whose variables come first (default: the model named like the section).
    **overrides : dict
        Key name -> :func:`fmu_key` overrides.
    """
    first = first or section
    items = sorted(fmu_variables().items(), key=lambda kv: kv[1][0] != first)
    out = {}
    for name, (_, v) in items:
        sec, key = name.split(".")
        if sec == section:
            out[key] = fmu_key(v, **overrides.get(key, {}))
    unknown = set(overrides) - set(out)
    if unknown:
        raise ValueError(f"overrides for keys no FMU carries: {sorted(unknown)}")
    return out


def max_eddy_cells() -> int:
    """The coil FMU's number of eddy cells (the size of its ``R_e`` array)."""
    return load_spec("coil").size("R_e")
