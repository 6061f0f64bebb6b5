"""Lumped-coil calibration files (``data/calibration/*.toml``).

Format::

    source = "how it was obtained"
    [eddy]
    R_e = [...]   # reluctance of each Foster eddy cell, A/Wb (> 0)
    G_e = [...]   # shorted-turn conductance of each cell, S (> 0)

See ``docs/lumped-model.md`` for the cell equations.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError
from .schema import Key, check, load_file

__all__ = ["EddyCells", "load_eddy", "CALIBRATION_SPEC"]

CALIBRATION_SPEC = {
    "eddy": {
        "R_e": Key("floats", lo=0, lo_open=True, unit="A/Wb", doc="cell reluctances"),
        "G_e": Key("floats", lo=0, lo_open=True, unit="S", doc="cell conductances"),
    },
}


@dataclass(frozen=True)
class EddyCells:
    """Foster eddy cells: reluctances ``R_e`` (A/Wb) and conductances ``G_e`` (S)."""

    R_e: np.ndarray
    G_e: np.ndarray

    @property
    def tau(self) -> np.ndarray:
        """Cell time constants ``G_e / R_e``, s."""
        return self.G_e / self.R_e


NO_EDDY = EddyCells(np.zeros(0), np.zeros(0))


def load_eddy(path: str | Path) -> EddyCells:
    """Read the ``[eddy]`` cells of a calibration file (other top-level keys are free)."""
    data = load_file(path)
    body = {"eddy": data.get("eddy", {})}
    sc = check(body, CALIBRATION_SPEC, str(path))["eddy"]
    if len(sc["R_e"]) != len(sc["G_e"]):
        raise InputError(str(path), "eddy.G_e", sc["G_e"],
                         f"a list as long as eddy.R_e ({len(sc['R_e'])} values)")
    return EddyCells(np.array(sc["R_e"]), np.array(sc["G_e"]))
