"""The monolithic lumped reference for a checked scenario (the application's entry point).

The model is :mod:`cosim.lumped.reference`; this module turns the checked scenario into
the library's typed parameters (:func:`cosim.lock_params.lock_params`, which reads the
calibration file of the eddy cells) and runs it.
"""

from __future__ import annotations

from .lock_params import coil_from_scenario, lock_params
from .lumped.reference import RunResult, junction_current
from .lumped.reference import simulate as simulate_lumped

__all__ = ["RunResult", "coil_from_scenario", "junction_current", "simulate"]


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
    return simulate_lumped(lock_params(sc), rtol=rtol, method=method, progress=progress)
