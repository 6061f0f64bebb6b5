"""Lumped-coil calibration files (``data/calibration/*.toml``).

Format::

    source = "how it was obtained"
    [eddy]
    R_e = [...]   # reluctance of each Foster eddy cell, A/Wb (> 0)
    G_e = [...]   # shorted-turn conductance of each cell, S (> 0)
    cell_flux = "armature"   # optional: the cells follow the armature's flux (default "coil")

See ``docs/lumped-model.md`` for the cell equations.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .errors import InputError
from .lumped.coil import CELL_FLUX
from .lumped.constants import MU0
from .lumped.eddy_cells import EddyCells
from .lumped.fit import Fit
from .results import atomic_path
from .schema import Key, check, load_file

__all__ = ["load_eddy", "load_cell_flux", "write_calibration", "CALIBRATION_SPEC"]

CALIBRATION_SPEC = {
    "eddy": {
        "R_e": Key("floats", lo=0, lo_open=True, unit="A/Wb", doc="cell reluctances"),
        "G_e": Key("floats", lo=0, lo_open=True, unit="S", doc="cell conductances"),
        "cell_flux": Key(
            "str",
            "coil",
            choices=CELL_FLUX,
            doc="the flux the cells follow: the coil's (leakage included) or the armature's",
        ),
    },
}


def _eddy(path: str | Path) -> dict:
    data = load_file(path)
    return check({"eddy": data.get("eddy", {})}, CALIBRATION_SPEC, str(path))["eddy"]


def load_cell_flux(path: str | Path) -> str:
    """The ``[eddy] cell_flux`` of a calibration file: ``"coil"`` (absent) or ``"armature"``.

    Parameters
    ----------
    path : str or Path
        Calibration TOML.
    """
    return str(_eddy(path)["cell_flux"])


def load_eddy(path: str | Path) -> EddyCells:
    """Read the ``[eddy]`` cells of a calibration file (other top-level keys are free)."""
    sc = _eddy(path)
    if len(sc["R_e"]) != len(sc["G_e"]):
        raise InputError(
            str(path), "eddy.G_e", sc["G_e"], f"a list as long as eddy.R_e ({len(sc['R_e'])} values)"
        )
    return EddyCells(np.array(sc["R_e"]), np.array(sc["G_e"]))


def write_calibration(path: str | Path, fit: Fit, A_eq: float, source: str, cell_flux: str = "coil") -> Path:
    """Write a calibration TOML (``[eddy] R_e, G_e``, and ``cell_flux`` unless ``"coil"``;
    ``[static]`` fitted reluctance)."""
    L_eq = MU0 * A_eq * fit.R_m
    fmt = lambda a: "[" + ", ".join(f"{v:.9g}" for v in a) + "]"  # noqa: E731
    flux = "" if cell_flux == "coil" else f'cell_flux = "{cell_flux}"   # the cells follow this flux\n'
    text = (
        f'source = "{source}"\n\n[eddy]\nR_e = {fmt(fit.R_e)}   # A/Wb\nG_e = {fmt(fit.G_e)}   # S\n{flux}'
        f"# time constants G_e/R_e (s): {fmt(fit.tau)}\n\n"
        f"[static]\nR_m = {fit.R_m:.9g}   # A/Wb, fitted static reluctance\n"
        f"gap_length = {L_eq:.9g}   # m, mu0 A_eq R_m = l + x0 + x of the held armature\n"
        f"rms_error_A = {fit.rms:.3g}\nmax_error_A = {fit.max_err:.3g}\ni_range_A = {fit.i_range:.6g}\n"
    )
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return Path(path)
