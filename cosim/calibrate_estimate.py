"""An estimate of ``selfsense calibrate FEM_CASE``'s time before its FEM work starts.

Three parts, each from a measurement on this machine:

- the static table: one opening's mesh and assembly and one static solve timed, times
  the openings and currents (:func:`cosim.fem_estimate.static_table_seconds`);
- the training transient: its mesh and assembly, one factorisation and one solve timed,
  times the measured step costs (:func:`cosim.fem_estimate.transient_seconds`);
- the cell fits ``n = 1 .. max_cells``: the cost of one evaluation of the fit's residual
  with ``n`` cells on a series of the training's length, the search's own work included,
  timed, times :data:`EVALS_PER_CELL` ``n`` evaluations (the variable-projection search of
  :func:`cosim.lumped.fit.fit_cells`, its three starts and finite-difference Jacobians
  together).
"""

from __future__ import annotations

import time

import numpy as np

__all__ = ["EVALS_PER_CELL", "fits_seconds", "estimate_line"]

#: residual evaluations of one fit per cell: counted on the held solid switch-on of
#: ``default.toml`` on a coarse mesh, 41 samples: 95, 187, 258, 418, 751, 2587 evaluations
#: for 1..6 cells; 401 samples: 159, 247, 354, 451, 561, 825 (95-430 per cell)
EVALS_PER_CELL = 130.0


def _eval_seconds(samples: int, n: int) -> float:
    """One residual evaluation of an ``n``-cell fit on ``samples`` samples, with the
    search's own work per evaluation (s): a bounded least-squares search of the fit's
    kind (:func:`scipy.optimize.least_squares`, trust region, finite-difference Jacobian)
    on a synthetic switch-on, stopped after a few evaluations, its wall time over the
    evaluations done (the first, with the imports, untimed)."""
    from scipy.optimize import least_squares

    from .lumped.fit import _model, _solve_runs

    t = np.linspace(0.0, 0.02, samples)
    psi = 4.0 * (1.0 - np.exp(-t / 5e-3))
    # a two-cell response (N = 1, R_m = 0.05) and a ripple no cell set fits
    i = _model(t, psi, [1e-3, 4e-3], 1.0, np.array([0.05, 0.5, 0.2])) + 2e-3 * np.sin(900.0 * t)
    res = lambda u: _model(t, psi, np.exp(u), 1.0, _solve_runs([(t, i, psi, None)], np.exp(u), 1.0, 0.05)) - i  # noqa: E731
    u0 = np.linspace(-9.0, -4.0, n)
    res(u0)
    t0 = time.perf_counter()
    r = least_squares(res, u0, bounds=(-14.0, 0.0), xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=8)
    return (time.perf_counter() - t0) / (r.nfev + n * r.njev)


def fits_seconds(samples: int, max_cells: int) -> float:
    """Seconds of the cell fits ``n = 1 .. max_cells`` on a training of ``samples``
    samples (see the module docstring).

    Parameters
    ----------
    samples : int
        Samples of the training transient.
    max_cells : int
        The most cells tried.
    """
    return sum(EVALS_PER_CELL * n * _eval_seconds(samples, n) for n in range(1, max_cells + 1))


def estimate_line(path: str, overrides, xs, cs, max_cells: int, dask: dict | None = None) -> str:
    """One line for stderr before the FEM work of
    :func:`cosim.calibrate_case.calibrate_case` starts: its static solves, training steps
    and cell fits, and their estimated time.

    Parameters
    ----------
    path : str
        FEM case TOML.
    overrides : sequence of str
        ``--set`` overrides.
    xs, cs : numpy.ndarray
        The table's openings (m) and currents (A).
    max_cells : int
        The most cells tried.
    dask : dict, optional
        ``{"workers": n, ...}``: the FEM work shared by ``n`` workers (their start not
        counted).
    """
    from .calibrate_case import _training_case
    from .fem_case import load_case, to_fem
    from .fem_estimate import static_table_seconds, transient_seconds

    case = load_case(path, overrides)
    t_tab = static_table_seconds(case, xs, cs)
    training = _training_case(path, case["materials"]["armature"], overrides)[0]
    t_tr, steps = transient_seconds(training)
    cells = max_cells if to_fem(case).armature.sigma > 0 else 0
    samples = int(round(training["run"]["stop_time"] / training["run"]["output_interval"])) + 1
    t_fit = fits_seconds(samples, cells)
    fem = t_tab + t_tr if dask is None else max(t_tr, (t_tab + t_tr) / dask.get("workers", 2))
    where = "" if dask is None else f" on {dask.get('workers', 2)} workers"
    return (
        f"calibrate: {xs.size} x {cs.size - 1} static solves, {steps} training steps{where}, "
        f"fits of 0..{cells} cells; about {fem + t_fit:.2g} s (FEM {fem:.2g} s: one opening's "
        f"static solve, one factorisation and one solve timed; fits {t_fit:.2g} s: one "
        "residual evaluation timed)"
    )
