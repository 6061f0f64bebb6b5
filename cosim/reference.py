"""The monolithic lumped reference for a checked scenario (the application's entry point).

The model is :mod:`cosim.lumped.reference`; this module turns the scenario's ``[coil]``
section into :class:`cosim.lumped.coil.CoilParams` (reading the calibration file of the
eddy cells) and runs it.
"""

from __future__ import annotations

from .calibration import load_eddy
from .lumped.coil import CoilParams
from .lumped.eddy_cells import NO_EDDY
from .lumped.reference import RunResult, junction_current
from .lumped.reference import simulate as simulate_lumped

__all__ = ["RunResult", "coil_from_scenario", "junction_current", "simulate"]


def coil_from_scenario(coil: dict) -> CoilParams:
    """Build :class:`CoilParams` from a checked ``[coil]`` section.

    Parameters
    ----------
    coil : dict
        The ``[coil]`` section (every key); ``eddy = "calibration"`` reads the cells of
        ``calibration``, ``model = "table"`` the static law of ``table``.

    Returns
    -------
    CoilParams
        The moving mass is ``m + m_door``.
    """
    eddy = load_eddy(coil["calibration"]) if coil["eddy"] == "calibration" else NO_EDDY
    m = coil["m"] + coil.get("m_door", 0.0)
    law = None
    if coil.get("model", "analytic") == "table":
        from .scenario import check_coil_table

        law = check_coil_table(coil["table"], "scenario")
    return CoilParams(coil["N"], coil["A_eq"], coil["l"], coil["x0"], coil["R_c"], m, eddy, law)


def simulate(sc: dict, rtol: float = 1e-10, method: str = "Radau", progress=None) -> RunResult:
    """Run the monolithic reference (:func:`cosim.lumped.reference.simulate`) for a
    checked scenario (:func:`cosim.scenario.load_scenario`).

    Parameters
    ----------
    sc : dict
        Checked scenario.
    rtol : float
        Relative tolerance of the integrator.
    method : str
        ``solve_ivp`` method for the stiff system.
    progress : callable, optional
        Called with the fraction done (0..1) now and then.

    Returns
    -------
    RunResult
        ``results.csv`` columns and ``summary.json`` figures.
    """
    return simulate_lumped(sc, coil_from_scenario(sc["coil"]), rtol=rtol, method=method, progress=progress)
