"""Calibration of the lumped coil's eddy cells from a transient with the armature held.

With the armature still, the lumped coil is linear (docs/lumped-model.md)::

    N^2 i(t) = R_m psi(t) + sum_k R_e[k] (psi(t) - psi_k(t)),   tau_k dpsi_k/dt = psi - psi_k

so for fixed time constants ``tau_k = G_e[k] / R_e[k]`` the current is linear in the
reluctances ``R_m`` and ``R_e[k]``. The fit is a variable projection: an outer search over
``log tau_k`` and, inside, a non-negative least-squares solve for the reluctances, on the
measured (FEM) ``i(t)`` and ``psi(t)``. The result is a calibration file for
``coil.eddy = "calibration"`` plus the fitted static reluctance, from which the
equivalent length follows (``l + x0 + x = mu0 A_eq R_m``).

:func:`fit_cells_runs` fits one cell set to several training runs at once, each with its
static law's current ``i_static(psi, x)`` along its own ``x(t)`` (a run with the armature
moving, or a high-voltage activation, besides the held switch-on); the objective is the
sum of the squared errors over all samples, each run's over its own current range (so a
run's weight is its number of samples, whatever its amplitude). With ``x_eddy`` factors
and a weight ``x_eddy_weight > 0`` it adds, on the runs that have them, the squared error
of the eddy-displacement (5.43) over its peak: at a given flux linkage ``psi`` a current
error ``e`` moves ``x_eddy`` by ``mu0 N^2 A_eq e / psi``, so a small current error at a
low flux (a high-voltage switch from the stand-by) is a large ``x_eddy`` error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares, nnls

__all__ = ["Fit", "lowpass", "fit_cells", "fit_cells_runs"]


@dataclass(frozen=True)
class Fit:
    """Fitted lumped coil: ``R_m`` (A/Wb), cells ``R_e`` (A/Wb), ``G_e`` (S), and the
    residual ``rms`` and ``max_err`` of the current (A) with the range of the data.

    Parameters
    ----------
    R_m : float
        Static reluctance of the magnetic circuit, A/Wb.
    R_e : ndarray
        Reluctance of each eddy cell, A/Wb.
    G_e : ndarray
        Conductance of each eddy cell, S.
    rms : float
        Root-mean-square residual of the current, A.
    max_err : float
        Largest residual of the current, A.
    i_range : float
        Range of the fitted current data, A.
    per_run : tuple of float
        Largest residual / current range of each training run (:func:`fit_cells_runs`;
        one entry for :func:`fit_cells`).
    per_run_rms : tuple of float
        RMS residual / current range of each training run.
    cost : float
        The fit's objective: the sum over all samples of (error / its run's range)^2,
        plus ``x_eddy_weight`` times the sum of (x_eddy error / its run's peak)^2.
    per_run_x_eddy : tuple of float
        Largest x_eddy error / peak of each run (NaN for a run without ``x_eddy``).
    """

    R_m: float
    R_e: np.ndarray
    G_e: np.ndarray
    rms: float
    max_err: float
    i_range: float
    per_run: tuple = ()
    per_run_rms: tuple = ()
    cost: float = math.nan
    per_run_x_eddy: tuple = ()

    @property
    def tau(self) -> np.ndarray:
        return self.G_e / self.R_e


def lowpass(t: np.ndarray, y: np.ndarray, tau: float) -> np.ndarray:
    """First-order low-pass ``tau dz/dt = y - z``, ``z(t0) = y(t0)``, exact for ``y``
    piecewise linear between samples.

    ``z[n+1] = a z[n] + (1 - a) y[n] + b (y[n+1] - y[n])`` with ``a = exp(-h/tau)`` and
    ``b = 1 - tau (1 - a)/h``; a recursive filter for uniform samples, a loop otherwise.

    Parameters
    ----------
    t : ndarray
        Sample times, s (increasing).
    y : ndarray
        Samples of the input.
    tau : float
        Time constant, s (> 0).
    """
    from scipy.signal import lfilter

    y = np.asarray(y, dtype=float)
    h = np.diff(t)
    if np.ptp(h) <= 1e-9 * h[0]:
        a = math.exp(-h[0] / tau)
        b = 1.0 - tau * (1.0 - a) / h[0]
        num, den = [b, 1.0 - a - b], [1.0, -a]
        # initial filter state so that z[0] = y[0] (a steady state at t0)
        zi = np.array([y[0] * (1.0 - b)])
        z, _ = lfilter(num, den, y, zi=zi)
        return z
    a_n = np.exp(-h / tau)
    b_n = 1.0 - tau / h * (1.0 - a_n)
    z = np.empty_like(y)
    z[0] = y[0]
    for n in range(len(h)):
        z[n + 1] = a_n[n] * z[n] + (1.0 - a_n[n]) * y[n] + (y[n + 1] - y[n]) * b_n[n]
    return z


def _design(t, psi, taus, N):
    cols = [psi / N**2] + [(psi - lowpass(t, psi, tau)) / N**2 for tau in taus]
    return np.column_stack(cols)


def _model(t, psi, taus, N, coef, i_static=None, A=None):
    """The lumped current of the fitted coefficients (A); ``A`` the run's design when
    already formed (:func:`_design`)."""
    A = _design(t, psi, taus, N) if A is None else A
    if i_static is not None:
        return i_static + A[:, 1:] @ coef[1:]
    return A @ coef


def _check(t, i, psi):
    if not (t.size == i.size == psi.size) or t.size < 4 or np.any(np.diff(t) <= 0):
        raise ValueError("calibration data: need >= 4 samples of time, i and psi with increasing time")


def _scale(i) -> float:
    """One over the current range of a run (1/A)."""
    return 1.0 / max(float(np.ptp(i)), 1e-30)


def _weight(i, n_runs: int) -> float:
    """A run's weight in the least squares: one over its current range (1 for a single
    run: unscaled)."""
    return _scale(i) if n_runs > 1 else 1.0


def _stacked(runs, taus, N, R_m, xw=(), designs=None):
    """The weighted design and right-hand side of all runs: each run's rows over its own
    current range; ``R_m`` None (fitted), a number (fixed) or NaN (the static currents);
    ``xw`` per run the x_eddy rows' weights (1/A, None: no rows), appended below;
    ``designs`` the runs' designs when already formed (:func:`_design`)."""
    designs = [_design(r[0], r[2], taus, N) for r in runs] if designs is None else designs
    As, bs = [], []
    for (_, i, _, i_st), A in zip(runs, designs):
        w = _weight(i, len(runs))
        if i_st is not None:
            As.append(w * A[:, 1:])
            bs.append(w * (i - i_st))
        elif R_m is not None:
            As.append(w * A[:, 1:])
            bs.append(w * (i - R_m * A[:, 0]))
        else:
            As.append(w * A)
            bs.append(w * i)
    for (_, i, _, i_st), f, A in zip(runs, xw, designs):
        if f is not None:  # only runs with i_static carry x_eddy rows (fit_cells_runs)
            As.append(f[:, None] * A[:, 1:])
            bs.append(f * (i - i_st))
    return np.vstack(As), np.concatenate(bs)


def _solve_runs(runs, taus, N, R_m, xw=(), designs=None):
    """Non-negative reluctances of all runs for the time constants ``taus``: ``(R_m,
    R_e...)`` (``R_m`` as given when fixed, NaN with static currents)."""
    A, rhs = _stacked(runs, taus, N, R_m, xw, designs)
    if A.shape[1] == 0:
        return np.array([R_m])
    scale = np.linalg.norm(A, axis=0)
    scale[scale == 0] = 1.0
    coef, _ = nnls(A / scale, rhs)
    coef = coef / scale
    return coef if R_m is None else np.concatenate([[R_m], coef])


def _errors(runs, taus, N, coef, designs=None):
    """The current error (A) of each run (``designs`` as in :func:`_stacked`)."""
    designs = [None] * len(runs) if designs is None else designs
    return [_model(t, psi, taus, N, coef, i_st, A) - i for (t, i, psi, i_st), A in zip(runs, designs)]


def _x_weights(runs, x_eddy, x_eddy_weight: float) -> tuple:
    """Per run the x_eddy rows' weights ``sqrt(x_eddy_weight) * factor`` (1/A), or None."""
    if x_eddy is None or x_eddy_weight <= 0.0:
        return ()
    if len(x_eddy) != len(runs):
        raise ValueError(f"fit_cells_runs: x_eddy has {len(x_eddy)} entries for {len(runs)} runs")
    out = []
    for r, f in zip(runs, x_eddy):
        if f is not None and (r[3] is None or np.shape(f) != r[0].shape):
            raise ValueError("fit_cells_runs: x_eddy factors need a run with i_static, one per sample")
        out.append(None if f is None else math.sqrt(x_eddy_weight) * np.asarray(f, float))
    return tuple(out)


def _search_taus(runs, N: float, cells: int, fixed, xw) -> np.ndarray:
    """The time constants (s) of the least objective (a few log-spaced starts)."""
    h_min = min(float(np.min(np.diff(r[0]))) for r in runs)
    span = max(float(r[0][-1] - r[0][0]) for r in runs)
    lo, hi = math.log(h_min) - 3.0, math.log(span) + 3.0

    def residual(u):
        tt = np.exp(u)
        designs = [_design(r[0], r[2], tt, N) for r in runs]  # formed once per evaluation
        coef = _solve_runs(runs, tt, N, fixed, xw, designs)
        err = _errors(runs, tt, N, coef, designs)
        rows = [e * _scale(r[1]) for e, r in zip(err, runs)]
        rows += [e * f for e, f in zip(err, xw) if f is not None]
        return np.concatenate(rows)

    best = None
    # a few log-spaced starts: the cost has local minima where cells swap
    for shift in (-0.25, 0.0, 0.25):
        u0 = np.linspace(lo + 4.0, hi - 4.0, cells) + shift * (hi - lo) / (cells + 1)
        r = least_squares(
            residual,
            np.clip(u0, lo, hi),
            bounds=(lo, hi),
            x_scale=1.0,
            xtol=1e-12,
            ftol=1e-15,
            gtol=1e-15,
            max_nfev=400,
        )
        if best is None or r.cost < best.cost:
            best = r
    assert best is not None  # three starts ran
    return np.exp(best.x)


def fit_cells_runs(
    runs, N: float, cells: int, R_m: float | None = None, x_eddy=None, x_eddy_weight: float = 0.0
) -> Fit:
    """Fit ``cells`` Foster eddy cells to several training transients at once.

    Parameters
    ----------
    runs : sequence of tuple
        ``(t, i, psi, i_static)`` per run: time (s), coil current (A), flux linkage (Wb)
        and the static law's current at each ``(psi, x(t))`` (A; None for a held armature
        whose static law is ``R_m``). With ``i_static`` given the cells carry
        ``i - i_static``.
    N : float
        Turns.
    cells : int
        Number of eddy cells.
    R_m : float, optional
        Static reluctance (A/Wb) of the runs without ``i_static``; fitted when omitted.
    x_eddy : sequence, optional
        Per run None or, at each sample, the x_eddy error over the run's x_eddy peak per
        ampere of current error (1/A; 0 outside the compared window), e.g.
        ``mu0 N^2 A_eq / (|psi| peak)``; runs with ``i_static`` only.
    x_eddy_weight : float
        Weight of the x_eddy term in the objective (0: the current alone).

    Returns
    -------
    Fit
        ``R_m`` NaN when every run has ``i_static``; ``rms`` and ``max_err`` over all
        samples (A), ``i_range`` the largest range, ``per_run`` each run's max error / range.
    """
    runs = [
        tuple(np.asarray(a, dtype=float) for a in r[:3])
        + (None if r[3] is None else np.asarray(r[3], float),)
        for r in runs
    ]
    for t, i, psi, _ in runs:
        _check(t, i, psi)
    if all(r[3] is not None for r in runs):
        R_m = math.nan
    elif any(r[3] is not None for r in runs) and R_m is None:
        raise ValueError("fit_cells_runs: runs with and without i_static need a fixed R_m")
    fixed = None if R_m is None else R_m
    xw = _x_weights(runs, x_eddy, x_eddy_weight)
    taus = _search_taus(runs, N, cells, fixed, xw) if cells > 0 else np.zeros(0)
    coef = _solve_runs(runs, taus, N, fixed, xw)
    R_m_fit, R_e = float(coef[0]), coef[1:]
    keep = R_e > 0
    R_e, taus = R_e[keep], taus[keep]
    order = np.argsort(taus)
    R_e, taus = R_e[order], taus[order]
    err = _errors(runs, taus, N, np.concatenate([[R_m_fit], R_e]))
    allerr = np.concatenate(err)
    x_cost = sum(float(np.sum((e * f) ** 2)) for e, f in zip(err, xw) if f is not None)
    factors = x_eddy if x_eddy is not None else [None] * len(runs)
    return Fit(
        R_m_fit,
        R_e,
        R_e * taus,
        float(np.sqrt(np.mean(allerr**2))),
        float(np.max(np.abs(allerr))),
        max(float(np.ptp(r[1])) for r in runs),
        tuple(float(np.max(np.abs(e)) * _scale(r[1])) for e, r in zip(err, runs)),
        tuple(float(np.sqrt(np.mean(e**2)) * _scale(r[1])) for e, r in zip(err, runs)),
        float(sum(np.sum((e * _scale(r[1])) ** 2) for e, r in zip(err, runs))) + x_cost,
        tuple(
            math.nan if f is None else float(np.max(np.abs(e * np.asarray(f, float))))
            for e, f in zip(err, factors)
        ),
    )


def fit_cells(t, i, psi, N: float, cells: int, R_m: float | None = None, i_static=None) -> Fit:
    """Fit ``cells`` Foster eddy cells (and ``R_m``) to a held-armature transient.

    Parameters
    ----------
    t, i, psi : array_like
        Time (s), coil current (A) and flux linkage (Wb) of the transient.
    N : float
        Turns.
    cells : int
        Number of eddy cells (0: the static reluctance only).
    R_m : float, optional
        Static reluctance (A/Wb) if known (from statics or a laminated run, which have
        the same DC field); fitted when omitted.
    i_static : array_like, optional
        The static (nonlinear, e.g. B-H table) law's current at each ``psi`` (A): the
        cells then carry ``i - i_static`` (a saturated-regime cell set) and the returned
        ``Fit.R_m`` is NaN.

    Returns
    -------
    Fit
    """
    return fit_cells_runs([(t, i, psi, i_static)], N, cells, R_m)
