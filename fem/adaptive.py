"""Error-controlled time stepping of the fixed-armature transient (variable-step BDF2).

The steps are ``h_k = h_max / 2^k`` (``k = 0..levels``): a step is halved when its
error estimate exceeds the tolerance (the step is redone) and doubled when the estimate
says the doubled step would pass and the time is a whole multiple of the doubled step,
so every multiple of ``h_max`` (the output grid) is a step time.

Scheme: BDF2 with a fixed leading coefficient, ``du/dt ~ (3 u_{n+1} - 4 u_n + u(t_n -
h)) / (2 h)``: after a doubling ``t_n - h`` is a step time, after a halving the
quadratic through the last three step values gives ``u(t_n - h)``; so a step size needs
one factorisation whatever the size of the step before.

Error estimate (Milne's device): the difference between the solution and the quadratic
extrapolation of the last three step values, times ``C_c / (C_c - C_p)`` with the error
constants of the corrector and of the predictor for the actual steps (``2/11`` for
equal steps), evaluated on the outputs the accuracy is wanted for, the coil current ``i``
and the flux linkage ``psi``; the error of a step relative to the quantity's magnitude
(with a floor of 1e-3 of its largest magnitude so far, so that a switch-on from zero is
not held to a relative error of a zero) must stay below ``tol``.

First step: implicit Euler with Richardson extrapolation, ``u_1 = 2 E(h/2) E(h/2) u_0 -
E(h) u_0`` (second order, L-stable), over ``h_max / 2^START_LEVEL``, from where the
controller grows (or halves) the step.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .assembly import Problem
from .motion import single_thread_blas
from .timeloop import StepLog, TransientResult, circuit_mass
from .transient import NAMES, StepOutputs, _energy0, _energy_nl, _field, _step_solver

__all__ = ["run_adaptive", "error_factor", "LEVELS", "START_LEVEL"]

#: the smallest step is h_max / 2^LEVELS
LEVELS = 8
#: the first step is h_max / 2^START_LEVEL
START_LEVEL = 3


def error_factor(h: float, ts: tuple) -> float:
    """``C_c / (C_c - C_p)``: the local error of the BDF2 step ``h`` (s) per unit
    difference between its solution and the quadratic extrapolation of the values at the
    times ``ts`` (s, relative to the step's start, the last 0): ``2/11`` for equal steps.

    Both error constants come from the cubic ``y = t^3 / 6``, which the extrapolation
    and BDF2 miss by their leading error terms.

    Parameters
    ----------
    h : float
        The step, s.
    ts : tuple of float
        The three times of the extrapolated values, s (``ts[-1] = 0``).
    """
    y = lambda t: t**3 / 6.0  # noqa: E731
    c_err = (1.5 * y(h) - 2.0 * y(0.0) + 0.5 * y(-h)) / h - h * h / 2.0
    e_c = -c_err / (1.5 / h)
    e_p = _extrapolate(ts, [y(t) for t in ts], h) - y(h)
    return e_c / (e_c - e_p)


def _extrapolate(ts, ys, t: float) -> float:
    """The quadratic through ``(ts, ys)`` at ``t`` (Lagrange)."""
    (t0, t1, t2), (y0, y1, y2) = ts, ys
    return (
        y0 * (t - t1) * (t - t2) / ((t0 - t1) * (t0 - t2))
        + y1 * (t - t0) * (t - t2) / ((t1 - t0) * (t1 - t2))
        + y2 * (t - t0) * (t - t1) / ((t2 - t0) * (t2 - t1))
    )


class _History:
    """The last three accepted steps: times (in ticks of the smallest step), unknowns,
    and the controlled outputs ``(i, psi)``."""

    def __init__(self, tick: float):
        self.tick = tick
        self.m: list[int] = []
        self.u: list[np.ndarray] = []
        self.q: list[np.ndarray] = []
        self.scale = np.zeros(2)

    def push(self, m: int, u: np.ndarray, q: np.ndarray) -> None:
        self.m, self.u, self.q = (self.m + [m])[-3:], (self.u + [u])[-3:], (self.q + [q])[-3:]
        self.scale = np.maximum(self.scale, np.abs(q))


def run_adaptive(
    P: Problem,
    V_th: Callable[[float], float],
    R_c: float,
    Rth: Callable[[float], float],
    h_max: float,
    n_out: int,
    tol: float,
    u0: np.ndarray,
    snapshot_every: int = 0,
    force: bool = True,
    progress: Callable[[float], None] | None = None,
    L_end: float = 0.0,
) -> TransientResult:
    """Step the fixed-armature field-circuit problem with error control; records at
    ``t = n h_max``, ``n = 0..n_out`` (the columns of :func:`fem.transient.run_transient`).

    Parameters
    ----------
    P : Problem
    V_th, Rth : callable
        Thevenin source voltage (V) and resistance (ohm) as functions of time (s).
    R_c : float
        Coil resistance, ohm.
    h_max : float
        Largest step and spacing of the records, s.
    n_out : int
        Number of record intervals.
    tol : float
        Local relative error per step of ``i`` and ``psi`` (-).
    u0 : ndarray
        Unknowns ``(A_free, i)`` at ``t = 0``.
    snapshot_every : int
        Keep the field every so many records (0: the first and the last).
    force : bool
        Compute the eggshell force.
    progress : callable, optional
        Called with the fraction of the run done (throttled).
    L_end : float
        End-turn inductance, H.

    Returns
    -------
    TransientResult
        ``factorizations``: one per step size used, two for the first step; the column
        ``h``: the step that ended at each record time, s.
    """
    Mx = circuit_mass(P, L_end)
    out = StepOutputs(P, Mx, force, L_end)
    solve, counters = _step_solver(P, Mx, out, R_c, Rth)
    keep, per_out = out.keep, 2**LEVELS
    tick = h_max / per_out
    log = StepLog(NAMES + ("h",), n_out, h_max, snapshot_every, progress)
    hist = _History(tick)
    hist.push(0, u0, np.array([u0[-1], out.psi(u0)]))
    A0 = _field(P, u0)
    with log.guard(), single_thread_blas():
        row0 = out.row(u0, np.zeros(keep.size), V_th(0.0), Rth(0.0), R_c, W=_energy0(P, A0))
        log.record(0, row0 + [0.0], lambda: (0.0, A0, np.zeros_like(A0)))
        m, k = _first_step(V_th, solve, out, hist, 2 ** (LEVELS - START_LEVEL)), START_LEVEL
        while m < n_out * per_out:
            m, k, rec = _bdf2_step(V_th, solve, out, hist, m, k, tol)
            if m % per_out == 0:
                u, (alpha, w1, w2), h, u_back = rec
                ud_k = alpha * u[keep] - (w1 * hist.u[-2][keep] + w2 * u_back[keep])
                row = out.row(u, ud_k, V_th(m * tick), Rth(m * tick), R_c, W=_energy_nl(P, u)) + [h]

                def snap(u=u, m=m, a=(alpha, w1, w2), us=(hist.u[-2], u_back)):
                    return (m * tick, _field(P, u), _field(P, a[0] * u - (a[1] * us[0] + a[2] * us[1])))

                log.record(m // per_out, row, snap)
    return log.result(counters["factorizations"], counters["newton_iterations"])


def _euler(solve, out: StepOutputs, V_th, u: np.ndarray, t_new: float, h: float) -> np.ndarray:
    b = out.Mb @ (u[out.keep] / h)
    b[-1] += V_th(t_new)
    return solve(1.0 / h, t_new, b, u)


def _first_step(V_th, solve, out, hist: _History, n_h: int) -> int:
    """The well-started first step: Richardson-extrapolated implicit Euler over ``n_h``
    ticks (second order); returns its end in ticks."""
    u0, h = hist.u[-1], n_h * hist.tick
    half = _euler(solve, out, V_th, _euler(solve, out, V_th, u0, h / 2, h / 2), h, h / 2)
    u1 = 2.0 * half - _euler(solve, out, V_th, u0, h, h)
    hist.push(n_h, u1, np.array([u1[-1], out.psi(u1)]))
    return n_h


def _back(hist: _History, m_back: int) -> np.ndarray:
    """The unknowns at the tick ``m_back``: a stored step, else the polynomial through the
    stored steps (the last three: a quadratic; the history of a halved step)."""
    if m_back in hist.m:
        return hist.u[hist.m.index(m_back)]
    ts = [float(mm - m_back) for mm in hist.m]
    c = [np.prod([(0.0 - tb) / (ta - tb) for tb in ts if tb != ta]) for ta in ts]
    u = np.zeros_like(hist.u[0])
    for cj, uj in zip(c, hist.u):
        u += cj * uj
    return u


def _bdf2_step(V_th, solve, out, hist: _History, m: int, k: int, tol: float):
    """One accepted BDF2 step from tick ``m`` at level ``k`` (halving and redoing while
    the estimate exceeds ``tol``); returns the new tick, the next level and
    ``(u, (alpha, w1, w2), h, u_back)`` of the step.

    The step is constant-step BDF2 on the history ``u(t_n)``, ``u(t_n - h)``: after a
    doubling ``t_n - h`` is a stored step, after a halving the quadratic through the
    last three gives it (fixed leading coefficient: one factorisation per step size)."""
    tick = hist.tick
    while True:
        n_h = 2 ** (LEVELS - k)
        h = tick * n_h
        alpha, w1, w2 = 1.5 / h, 2.0 / h, -0.5 / h
        t = (m + n_h) * tick
        u_back = _back(hist, m - n_h)
        b = out.Mb @ (w1 * hist.u[-1][out.keep] + w2 * u_back[out.keep])
        b[-1] += V_th(t)
        u = solve(alpha, t, b, hist.u[-1])
        q = np.array([u[-1], out.psi(u)])
        err = 0.0
        if len(hist.m) == 3:
            ts = tuple((mm - m) * tick for mm in hist.m)
            pred = np.array([_extrapolate(ts, [qq[j] for qq in hist.q], h) for j in range(2)])
            scale = np.maximum(np.abs(q), 1e-3 * np.maximum(hist.scale, np.abs(q))) + 1e-300
            err = float(np.max(np.abs(error_factor(h, ts) * (q - pred)) / scale)) / tol
        if err <= 1.0 or k == LEVELS:
            break
        k += 1  # reject: halve and redo
    hist.push(m + n_h, u, q)
    steady = len(hist.m) == 3 and hist.m[2] - hist.m[1] == hist.m[1] - hist.m[0] == n_h
    if k > 0 and steady and err * 8.0 < 0.5 and (m + n_h) % (2 * n_h) == 0:
        k -= 1  # the doubled step's estimate (8x for third order) stays within half of tol
    return m + n_h, k, (u, (alpha, w1, w2), h, u_back)
