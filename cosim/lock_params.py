"""A checked scenario as the lumped library's typed parameters (:mod:`cosim.lumped.params`).

Each field takes the scenario key of its name; the only translations are the words
(``"none"``/``"learn"`` -> ``None``) and the two keys the coil folds into others
(:data:`FOLDED`). A test keeps the fields and :data:`cosim.scenario.SCENARIO_SPEC` in
step, so the scenario spec stays the one source of names, ranges and defaults.
"""

from __future__ import annotations

from dataclasses import fields
from typing import Any

from .calibration import load_eddy
from .lumped.coil import CoilParams
from .lumped.eddy_cells import NO_EDDY
from .lumped.params import CircuitParams, DetectorParams, LoadParams, LockParams, RunParams

__all__ = [
    "FOLDED",
    "APPLICATION_ONLY",
    "SECTIONS",
    "coil_from_scenario",
    "circuit_params",
    "detector_params",
    "load_params",
    "run_params",
    "lock_params",
]

#: Scenario keys with no field of their own: key -> the field that carries them.
FOLDED = {
    "coil.m_door": "coil.m",
    "coil.calibration": "coil.eddy",
    "coil.eddy_curve": "coil.curve",
    "coil.model": "coil.law",
    "coil.table": "coil.law",
}

#: Scenario keys the application alone reads (limits of a run, checked on loading).
APPLICATION_ONLY = frozenset({"run.max_rows", "run.max_steps"})

#: Scenario section -> parameter class.
SECTIONS = {
    "run": RunParams,
    "coil": CoilParams,
    "circuit": CircuitParams,
    "detector": DetectorParams,
    "load": LoadParams,
}


def _build(cls, sec: dict, **translated: Any):
    """``cls`` from the keys of ``sec`` named like its fields (a field with a default may
    be absent from ``sec``)."""
    values = {**{k: v for k, v in sec.items() if k in {f.name for f in fields(cls)}}, **translated}
    return cls(**values)


def _word(value: Any, word: str) -> Any:
    return None if value == word else value


def coil_from_scenario(coil: dict) -> CoilParams:
    """The coil of a checked ``[coil]`` section.

    Parameters
    ----------
    coil : dict
        The ``[coil]`` section (every key); ``eddy = "calibration"`` reads the cells of
        ``calibration``, ``eddy = "curve"`` the eddy-displacement curve of ``eddy_curve``,
        ``model = "table"`` the static law of ``table``.

    Returns
    -------
    CoilParams
        The moving mass is ``m + m_door``.
    """
    eddy = load_eddy(coil["calibration"]) if coil["eddy"] == "calibration" else NO_EDDY
    law = None
    if coil.get("model", "analytic") == "table":
        from .scenario import check_coil_table

        law = check_coil_table(coil["table"], "scenario")
    curve = None
    if coil["eddy"] == "curve":
        from .scenario import check_eddy_curve

        curve = check_eddy_curve(coil["eddy_curve"], "scenario")
    return _build(CoilParams, coil, m=coil["m"] + coil.get("m_door", 0.0), eddy=eddy, law=law, curve=curve)


def run_params(run: dict) -> RunParams:
    """The ``[run]`` section as :class:`RunParams`."""
    return _build(RunParams, run)


def circuit_params(circuit: dict) -> CircuitParams:
    """The ``[circuit]`` section as :class:`CircuitParams` (``t_trigger = "none"``: None)."""
    return _build(CircuitParams, circuit, t_trigger=_word(circuit["t_trigger"], "none"))


def detector_params(det: dict) -> DetectorParams:
    """The ``[detector]`` section as :class:`DetectorParams` (``"learn"``: None)."""
    return _build(
        DetectorParams, det, theta0=_word(det["theta0"], "learn"), sigma=_word(det["sigma"], "learn")
    )


def load_params(load: dict) -> LoadParams:
    """The ``[load]`` section as :class:`LoadParams`."""
    return _build(LoadParams, load)


def lock_params(sc: dict) -> LockParams:
    """A checked scenario (:func:`cosim.scenario.load_scenario`) as :class:`LockParams`."""
    return LockParams(
        run=run_params(sc["run"]),
        coil=coil_from_scenario(sc["coil"]),
        circuit=circuit_params(sc["circuit"]),
        detector=detector_params(sc["detector"]),
        load=load_params(sc["load"]),
    )
