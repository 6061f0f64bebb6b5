"""Kinematic metrics of a reach and numerical checks of the thesis's stability conditions.

The movement is the speed window (:func:`movement_window`): from the time the
end-effector speed first rises to 2 % of its peak (the peak over the whole record) to the
time it last falls below 2 % of it, both interpolated between samples. Over that window
(:func:`reach_metrics`):

- straightness: largest perpendicular deviation from the chord (start to target) over
  the chord length (0 for a straight reach);
- peak-to-mean speed ratio (1.875 for a whole minimum-jerk reach, 1.739 through the 2 %
  window: :func:`minimum_jerk_reference`);
- acceleration/deceleration time ratio (window start to peak over peak to window end;
  1 for a symmetric bell) and the peak fraction (window start to peak over the window;
  0.5 for a symmetric bell);
- the peak fraction of the main bell alone, up to the first fall below 2 % after the
  peak (:func:`bell_end`; the same as the peak fraction when there is no rebound);
- log dimensionless jerk ``-ln(T^3 / v_peak^2 int |d^2 v/dt^2|^2 dt)`` (-5.32 for a whole
  minimum-jerk reach, -4.75 through the 2 % window; more negative is less smooth).

Over the whole record: the number of speed peaks (local maxima with a prominence of at
least 5 % of the peak) and the settling time (distance to the target stays below 2 % of
the initial distance).

Checks: the conditions (2.8)-(2.9) of theorem 2.1.3 along a trajectory, and the damping
bound (2.33) in its a-posteriori form, from the integrated closed loop (2.13).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import cumulative_trapezoid
from scipy.signal import find_peaks

from .errors import ArmParameterError

__all__ = [
    "straightness",
    "peak_to_mean_speed",
    "accel_decel_ratio",
    "speed_peaks",
    "settling_time",
    "log_dimensionless_jerk",
    "movement_window",
    "bell_end",
    "minimum_jerk_reference",
    "reach_metrics",
    "stability_conditions",
    "damping_bound",
    "lyapunov_w",
    "H_FORMS",
]


def _path(x) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.ndim != 2 or x.shape[1] != 2 or x.shape[0] < 2:
        raise ArmParameterError(f"a path must be an (N >= 2, 2) array, got shape {x.shape}")
    return x


def straightness(x, x_d=None) -> float:
    """Largest perpendicular distance of the path from the chord over the chord length.

    Parameters
    ----------
    x : array_like (N, 2)
        Path, m.
    x_d : array_like, optional
        End of the chord (default: the last point of the path).

    Examples
    --------
    >>> straightness([[0, 0], [0.5, 0.1], [1, 0]])
    0.1
    """
    x = _path(x)
    end = x[-1] if x_d is None else np.asarray(x_d, dtype=float)
    d = end - x[0]
    L = float(np.hypot(*d))
    if L == 0:
        raise ArmParameterError("the chord has zero length")
    r = x - x[0]
    perp = np.abs(r[:, 0] * d[1] - r[:, 1] * d[0]) / L
    return float(perp.max() / L)


def peak_to_mean_speed(t, speed) -> float:
    """Peak speed over the mean speed on the given window (1.875 for minimum jerk).

    Parameters
    ----------
    t : array_like
        Time, s.
    speed : array_like
        End-effector speed at ``t``, m/s.
    """
    t, s = np.asarray(t, dtype=float), np.asarray(speed, dtype=float)
    mean = np.trapezoid(s, t) / (t[-1] - t[0])
    return float(s.max() / mean)


def accel_decel_ratio(t, speed) -> float:
    """Time from the window start to the peak over the time from the peak to the end.

    Parameters
    ----------
    t : array_like
        Time, s.
    speed : array_like
        End-effector speed at ``t``, m/s.
    """
    t, s = np.asarray(t, dtype=float), np.asarray(speed, dtype=float)
    i = int(np.argmax(s))
    dec = t[-1] - t[i]
    return float((t[i] - t[0]) / dec) if dec > 0 else float("inf")


def speed_peaks(speed, prominence: float = 0.05) -> int:
    """Number of local maxima of the speed with a prominence of at least ``prominence``
    times the peak speed (the global peak counts, also at an end of the window).

    Parameters
    ----------
    speed : array_like
        End-effector speed, m/s.
    prominence : float
        Relative prominence a maximum needs to count.
    """
    s = np.asarray(speed, dtype=float)
    top = s.max()
    if top <= 0:
        return 0
    padded = np.concatenate([[0.0], s, [0.0]])  # a maximum at an end still counts
    peaks, _ = find_peaks(padded, prominence=prominence * top)
    return int(peaks.size)


def settling_time(t, x, x_d, tol: float = 0.02) -> float:
    """First time after which ``|x - x_d|`` stays below ``tol`` times its initial value, s
    (``inf`` if it never does within the record).

    Parameters
    ----------
    t : array_like
        Time, s.
    x : array_like (N, 2)
        Path, m.
    x_d : array_like
        Target, m.
    tol : float
        Settling band as a fraction of the initial distance.
    """
    t, x = np.asarray(t, dtype=float), _path(x)
    dist = np.hypot(*(x - np.asarray(x_d, dtype=float)).T)
    bound = tol * dist[0]
    outside = np.nonzero(dist > bound)[0]
    if outside.size == 0:
        return float(t[0])
    k = outside[-1]
    return float(t[k + 1]) if k + 1 < t.size else float("inf")


def movement_window(t, speed, threshold: float = 0.02) -> tuple[float, float]:
    """Start and end of the movement by speed: the time the speed first rises to
    ``threshold`` times its peak and the time it last falls below it, s.

    The peak is taken over the whole record; both crossings are interpolated linearly
    between samples (a record that starts or ends above the threshold gives its first or
    last time). The rule is symmetric in time, so a symmetric bell reads symmetric
    whatever the threshold (a distance band, by contrast, cuts the slow end of the
    deceleration: a minimum-jerk reach read accel/decel 1.37 through a 2 % distance band).

    Parameters
    ----------
    t : array_like
        Time, s.
    speed : array_like
        End-effector speed at ``t``, m/s.
    threshold : float
        Fraction of the peak speed that marks the start and the end (0 < threshold < 1).

    Examples
    --------
    >>> t = [0.0, 1.0, 2.0, 3.0, 4.0]
    >>> movement_window(t, [0.0, 0.5, 1.0, 0.5, 0.0], threshold=0.25)
    (0.5, 3.5)
    """
    t, s = np.asarray(t, dtype=float), np.asarray(speed, dtype=float)
    if not 0.0 < threshold < 1.0:
        raise ArmParameterError(f"threshold must be in (0, 1), got {threshold!r}")
    if t.shape != s.shape or t.size < 2:
        raise ArmParameterError(f"t and speed must be equal-length records (>= 2), got {t.shape}, {s.shape}")
    top = s.max()
    if not top > 0:
        raise ArmParameterError("the end-effector never moves: no movement window")
    level = threshold * top
    above = np.nonzero(s >= level)[0]
    i, j = int(above[0]), int(above[-1])

    def cross(a, b):  # time between samples a and b where s = level
        return float(t[a] + (level - s[a]) * (t[b] - t[a]) / (s[b] - s[a]))

    t_on = float(t[0]) if i == 0 else cross(i - 1, i)
    t_off = float(t[-1]) if j == t.size - 1 else cross(j, j + 1)
    return t_on, t_off


def bell_end(t, speed, threshold: float = 0.02) -> float:
    """End of the main bell: the first time after the peak that the speed falls below
    ``threshold`` times its peak, s (interpolated; the last time if it never does).

    Equal to the end of :func:`movement_window` for a single bell; earlier when the
    speed rises again (a rebound or an overshoot's return).

    Parameters
    ----------
    t : array_like
        Time, s.
    speed : array_like
        End-effector speed at ``t``, m/s.
    threshold : float
        Fraction of the peak speed (0 < threshold < 1).

    Examples
    --------
    >>> bell_end([0, 1, 2, 3, 4, 5, 6], [0, 1, 0, 0.5, 0, 0, 0], threshold=0.25)
    1.75
    """
    t, s = np.asarray(t, dtype=float), np.asarray(speed, dtype=float)
    movement_window(t, s, threshold)  # same checks
    i = int(np.argmax(s))
    level = threshold * s[i]
    below = np.nonzero(s[i:] < level)[0]
    if below.size == 0:
        return float(t[-1])
    j = i + int(below[0])
    return float(t[j - 1] + (level - s[j - 1]) * (t[j] - t[j - 1]) / (s[j] - s[j - 1]))


def _peak_time(t, s) -> tuple[float, float]:
    """Time (s) and value (m/s) of the largest sample, refined by the parabola through
    it and its neighbours (exact for a quadratic top; error O(dt^3) otherwise)."""
    i = int(np.argmax(s))
    if 0 < i < s.size - 1:
        y0, y1, y2 = s[i - 1], s[i], s[i + 1]
        den = y0 - 2 * y1 + y2
        if den < 0:
            d = 0.5 * (y0 - y2) / den  # offset in samples, |d| <= 1/2
            h = 0.5 * (t[i + 1] - t[i - 1])
            return float(t[i] + d * h), float(y1 - 0.25 * (y0 - y2) * d)
    return float(t[i]), float(s[i])


def _clip(t, t_on: float, t_off: float, *series):
    """The samples strictly inside ``(t_on, t_off)`` with both ends added by linear
    interpolation; returns the clipped time and each series (1-D or (N, k))."""
    inside = (t > t_on) & (t < t_off)
    tt = np.concatenate([[t_on], t[inside], [t_off]])
    out = [tt]
    for y in series:
        y = np.asarray(y, dtype=float)
        ends = [
            np.interp(te, t, y)
            if y.ndim == 1
            else np.array([np.interp(te, t, y[:, c]) for c in range(y.shape[1])])
            for te in (t_on, t_off)
        ]
        out.append(np.concatenate([ends[0][None], y[inside], ends[1][None]]))
    return out


def minimum_jerk_reference(threshold: float = 0.02, n: int = 200_001) -> dict:
    """Metrics of a minimum-jerk reach measured through the same speed window as
    :func:`reach_metrics` (the reference a simulated reach is compared with).

    Parameters
    ----------
    threshold : float
        Fraction of the peak speed that bounds the window.
    n : int
        Samples of the analytic profile inside the window.

    Returns
    -------
    dict
        ``accel_decel_ratio`` (1), ``peak_fraction`` (0.5), ``peak_to_mean`` (1.875 over
        the whole movement; 1.739 over the 2 % window, which drops the slow ends),
        ``log_dimensionless_jerk`` (-ln 204.8 = -5.32 over the whole movement; -4.75
        over the 2 % window), and
        ``window`` (start and end of the window as fractions of the movement time).

    Examples
    --------
    >>> round(minimum_jerk_reference(0.02)["peak_to_mean"], 4)
    1.739
    """
    if not 0.0 < threshold < 1.0:
        raise ArmParameterError(f"threshold must be in (0, 1), got {threshold!r}")
    # v = 30 tau^2 (1 - tau)^2 (L/T), peak 1.875 at tau = 1/2: the window is where
    # tau (1 - tau) >= sqrt(threshold * 1.875 / 30)
    p = np.sqrt(threshold * 1.875 / 30.0)
    a = 0.5 - np.sqrt(0.25 - p)
    tau = np.linspace(a, 1.0 - a, n)
    pos = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    jerk = 60 - 360 * tau + 360 * tau**2
    T = 1.0 - 2 * a
    return {
        "accel_decel_ratio": 1.0,
        "peak_fraction": 0.5,
        "peak_to_mean": float(1.875 / ((pos[-1] - pos[0]) / T)),
        "log_dimensionless_jerk": float(-np.log(T**3 / 1.875**2 * np.trapezoid(jerk**2, tau))),
        "window": (float(a), float(1.0 - a)),
    }


def log_dimensionless_jerk(t, v, a=None) -> float:
    """``-ln(T^3 / v_peak^2 * int |d^2 v / dt^2|^2 dt)`` of a velocity record ``v`` (N, 2)
    on a uniform grid ``t`` (the window is the whole record).

    With the acceleration ``a`` (N, 2) from the model, the jerk is one difference of it
    (second order); otherwise two differences of ``v``, which amplify integration noise.

    Parameters
    ----------
    t : array_like
        Time, s (uniform grid).
    v : array_like (N, 2)
        End-effector velocity, m/s.
    a : array_like (N, 2), optional
        End-effector acceleration, m/s^2.
    """
    t, v = np.asarray(t, dtype=float), np.asarray(v, dtype=float)
    h = t[1] - t[0]
    if a is None:
        a = np.gradient(v, h, axis=0, edge_order=2)
    a2 = np.gradient(np.asarray(a, dtype=float), h, axis=0, edge_order=2)
    T = t[-1] - t[0]
    vpk = np.hypot(v[:, 0], v[:, 1]).max()
    integral = np.trapezoid(np.sum(a2**2, axis=1), t)
    return float(-np.log(T**3 / vpk**2 * integral))


def reach_metrics(t, x, v, x_d, tol: float = 0.02, a=None, threshold: float = 0.02) -> dict:
    """All the metrics of a reach.

    The movement is the speed window of :func:`movement_window` (speed above
    ``threshold`` times its peak, first rise to last fall). Straightness (from the start
    point ``x[0]`` to the target), peak-to-mean speed, accel/decel ratio, peak fraction
    and jerk are taken over that window; the speed peaks are counted over the whole
    record (a rebound after the main movement counts); the settling time is the
    distance band of :func:`settling_time`.

    Parameters
    ----------
    t : array_like
        Time, s (uniform grid).
    x, v : array_like (N, 2)
        End-effector path (m) and velocity (m/s).
    x_d : array_like
        Target, m.
    tol : float
        Settling band as a fraction of the initial distance.
    a : array_like (N, 2), optional
        End-effector acceleration, m/s^2, for the jerk.
    threshold : float
        Fraction of the peak speed that bounds the movement window.

    Returns
    -------
    dict
        ``straightness``, ``peak_to_mean``, ``accel_decel_ratio``, ``peak_fraction``
        (time from the movement start to the peak over the movement time; 0.5 for a
        symmetric bell), ``bell_end`` (s, :func:`bell_end`) and ``bell_peak_fraction``
        (the same fraction for the main bell alone, from the movement start to
        ``bell_end``), ``n_peaks``, ``movement_start``, ``movement_end``,
        ``movement_time`` (s), ``settling_time`` (s), ``t_peak`` (s), ``v_peak`` (m/s),
        ``log_dimensionless_jerk``, ``final_error`` (m).
    """
    t, x, v = np.asarray(t, dtype=float), _path(x), np.asarray(v, dtype=float)
    s = np.hypot(v[:, 0], v[:, 1])
    t_on, t_off = movement_window(t, s, threshold)
    t_pk, v_pk = _peak_time(t, s)
    tw, sw, xw = _clip(t, t_on, t_off, s, x)
    dur = t_off - t_on
    dec = t_off - t_pk
    t_bell = bell_end(t, s, threshold)
    inside = (t >= t_on) & (t <= t_off)  # uniform samples for the jerk
    if np.count_nonzero(inside) < 5:
        inside = slice(max(0, int(np.searchsorted(t, t_on)) - 2), int(np.searchsorted(t, t_off)) + 3)
    return {
        "straightness": straightness(np.vstack([x[:1], xw]), x_d),
        "peak_to_mean": float(v_pk / (np.trapezoid(sw, tw) / dur)),
        "accel_decel_ratio": float((t_pk - t_on) / dec) if dec > 0 else float("inf"),
        "peak_fraction": float((t_pk - t_on) / dur),
        "bell_end": t_bell,
        "bell_peak_fraction": float((t_pk - t_on) / (t_bell - t_on)),
        "n_peaks": speed_peaks(s),
        "movement_start": t_on,
        "movement_end": t_off,
        "movement_time": float(dur),
        "settling_time": settling_time(t, x, x_d, tol),
        "t_peak": t_pk,
        "v_peak": v_pk,
        "log_dimensionless_jerk": log_dimensionless_jerk(
            t[inside], v[inside], None if a is None else np.asarray(a)[inside]
        ),
        "final_error": float(np.hypot(*(x[-1] - np.asarray(x_d, dtype=float)))),
    }


#: forms of the S term of h (2.10)/(A.3): the corrected ``-1/2 Hdot + S`` (what the
#: inner product (A.1) gives) and the thesis's printed ``-1/2 Hdot - S``
H_FORMS = ("corrected", "printed")


def lyapunov_w(arm, q, qd, k: float, C, x_d) -> float:
    """The function ``W`` of (A.4) at one state of the Jacobian transpose loop, J:

        W = 1/2 p^T H p + k/2 dx^T (2 I - k J C^-1 H C^-1 J^T) dx,  p = qd + k C^-1 J^T dx.

    Parameters
    ----------
    arm : PlanarArm
    q, qd : array_like
        Joint angles (rad) and rates (rad/s).
    k : float
        Scalar stiffness K of (2.1), N/m.
    C : array_like
        Joint damping (diagonal), N m s/rad.
    x_d : array_like
        Target, m.
    """
    q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
    Ci = np.diag(1.0 / np.broadcast_to(np.asarray(C, dtype=float), (arm.n,)))
    H, J = arm.mass_matrix(q), arm.jacobian(q)
    dx = arm.forward_kinematics(q) - np.asarray(x_d, dtype=float)
    p = qd + k * Ci @ J.T @ dx
    M = 2 * np.eye(2) - k * J @ Ci @ H @ Ci @ J.T
    return float(0.5 * p @ H @ p + 0.5 * k * dx @ M @ dx)


def _h(arm, q, qd, dx, Ci, form: str) -> float:
    """h of (2.10)/(A.3), W; ``form`` picks the sign of its S term."""
    H, J = arm.mass_matrix(q), arm.jacobian(q)
    Hd, S = arm.mass_matrix_dot(q, qd), arm.skew_matrix(q, qd)
    Jd = arm.jacobian_dot(q, qd)
    gyro = -0.5 * Hd + (S if form == "corrected" else -S)
    return float(dx @ J @ Ci @ gyro @ qd - dx @ Jd @ Ci @ H @ qd - qd @ J.T @ J @ Ci @ H @ qd)


def stability_conditions(arm, traj, k: float, C, x_d, gamma: float, form: str = "corrected") -> dict:
    """Evaluate the conditions (2.8)-(2.9) of theorem 2.1.3 along a trajectory of the
    Jacobian transpose controller ``u = -C qd - k J^T (x - x_d)``.

    Parameters
    ----------
    arm : PlanarArm
    traj : Trajectory
    k : float
        Scalar stiffness K of (2.1), N/m.
    C : array_like
        Joint damping (diagonal), N m s/rad.
    x_d : array_like
        Target, m.
    gamma : float
        Convergence rate of the theorem, 1/s.
    form : {"corrected", "printed"}
        S term of h (2.10)/(A.3): ``(-1/2 Hdot + S)``, which the inner product (A.1)
        gives and which makes (A.5) an identity, or ``(-1/2 Hdot - S)`` as printed.

    Returns
    -------
    dict
        ``lhs`` (array of ``K h + f`` of 2.8, W), ``holds_2_8`` (fraction of samples where
        it is >= 0), ``h`` (array, W), ``w`` (array of W of A.4, J), ``w_rate`` (array of
        the right side of the equality in (A.5), ``-qd^T C qd - K^2 dx^T J C^-1 J^T dx -
        K h``, W), ``eig_min``/``eig_max`` (array of the extreme eigenvalues of
        ``2 I - K J C^-1 H C^-1 J^T``), ``b`` and ``a`` (their bounds over the trajectory;
        (2.9) holds with ``b > 0``).
    """
    if form not in H_FORMS:
        raise ArmParameterError(f"form must be one of {H_FORMS}, got {form!r}")
    C = np.diag(np.broadcast_to(np.asarray(C, dtype=float), (arm.n,)))
    Ci = np.linalg.inv(C)
    x_d = np.asarray(x_d, dtype=float)
    lhs, hs, ws, rates, emin, emax = [], [], [], [], [], []
    for q, qd, x in zip(traj.q, traj.qd, traj.x):
        H, J = arm.mass_matrix(q), arm.jacobian(q)
        dx = x - x_d
        h = _h(arm, q, qd, dx, Ci, form)  # (2.10)
        f = (
            qd @ (C - gamma / 2 * H - gamma * k / 4 * H) @ qd
            + k * dx @ (k * J @ Ci @ J.T - gamma * np.eye(2) - gamma * J @ Ci @ H @ Ci @ J.T) @ dx
        )  # (2.11)
        lhs.append(k * h + f)
        hs.append(h)
        ws.append(lyapunov_w(arm, q, qd, k, np.diag(C), x_d))
        rates.append(-qd @ C @ qd - k**2 * dx @ J @ Ci @ J.T @ dx - k * h)  # (A.5)
        ev = np.linalg.eigvalsh(2 * np.eye(2) - k * J @ Ci @ H @ Ci @ J.T)  # (2.9)
        emin.append(ev[0])
        emax.append(ev[-1])
    lhs_a, emin_a, emax_a = np.array(lhs), np.array(emin), np.array(emax)
    return {
        "lhs": lhs_a,
        "holds_2_8": float(np.mean(lhs_a >= 0)),
        "h": np.array(hs),
        "w": np.array(ws),
        "w_rate": np.array(rates),
        "eig_min": emin_a,
        "eig_max": emax_a,
        "b": float(emin_a.min()),
        "a": float(emax_a.max()),
    }


def damping_bound(arm, traj, k: float, C, x_d) -> dict:
    """A-posteriori form of the singularity-avoidance damping bound (2.33).

    Parameters
    ----------
    arm : PlanarArm
    traj : Trajectory
        A reach under ``u = -C qd - k J^T (x - x_d)``.
    k : float
        Scalar stiffness, N/m.
    C : array_like
        Joint damping, N m s/rad.
    x_d : array_like
        Target, m.

    Notes
    -----
    Integrating the closed loop gives (2.13):
    ``C (q(t) - q(0)) = r(t) = -H qd + H0 qd0 + int (1/2 dH/dt - S) qd - k int J^T dx``.
    The joints i >= 2 stay on ``q_i >= 0`` (2.12) iff ``c_i >= -r_i(t) / q_i(0)`` for
    all t, so ``c_req,i = max_t(-r_i(t)) / q_i(0)`` is the bound (2.33) with the
    trajectory's own values in place of the constants A and L.

    Returns
    -------
    dict
        ``c_required`` (per joint, N m s/rad; the first joint has no bound: nan),
        ``satisfied`` (bool per joint i >= 2), ``identity_residual`` (largest
        ``|C (q - q0) - r|``, N m s: a check of the dynamics and of the integration).
    """
    n = arm.n
    Cm = np.diag(np.broadcast_to(np.asarray(C, dtype=float), (n,)))
    x_d = np.asarray(x_d, dtype=float)
    t, q, qd = traj.t, traj.q, traj.qd
    Hq = np.array([arm.mass_matrix(a) @ b for a, b in zip(q, qd)])
    gyro = np.array([(0.5 * arm.mass_matrix_dot(a, b) - arm.skew_matrix(a, b)) @ b for a, b in zip(q, qd)])
    spring = np.array([arm.jacobian(a).T @ (x - x_d) for a, x in zip(q, traj.x)])
    r = (
        -Hq
        + Hq[0]
        + cumulative_trapezoid(gyro, t, axis=0, initial=0)
        - k * cumulative_trapezoid(spring, t, axis=0, initial=0)
    )
    resid = float(np.abs((q - q[0]) @ Cm.T - r).max())
    need = np.full(n, np.nan)
    ok = np.ones(n, dtype=bool)
    for i in range(1, n):
        if q[0, i] > 0:
            need[i] = max(0.0, float(np.max(-r[:, i]))) / q[0, i]
            ok[i] = Cm[i, i] >= need[i]
    return {"c_required": need, "satisfied": ok[1:], "identity_residual": resid}
