"""Kinematic metrics of a reach and numerical checks of the thesis's stability conditions.

Metrics of the end-effector path ``x(t)`` and speed ``|v(t)|``:

- straightness: largest perpendicular deviation from the chord (start to target) over
  the chord length (0 for a straight reach);
- peak-to-mean speed ratio over the movement (1.875 for a minimum-jerk reach);
- acceleration/deceleration time ratio (time to peak speed over time from the peak to
  the end of the movement; 1 for a symmetric bell);
- number of speed peaks (local maxima with a prominence of at least 5 % of the peak);
- settling time (distance to the target stays below 2 % of the initial distance);
- log dimensionless jerk ``-ln(T^3 / v_peak^2 int |d^2 v/dt^2|^2 dt)`` (about -5.32 for
  a minimum-jerk reach; more negative is less smooth).

Checks: the conditions (2.8)-(2.9) of theorem 2.1.3 along a trajectory, and the damping
bound (2.33) in its a-posteriori form, from the integrated closed loop (2.13).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import cumulative_trapezoid
from scipy.signal import find_peaks

from .errors import ArmParameterError

__all__ = [
    "straightness", "peak_to_mean_speed", "accel_decel_ratio", "speed_peaks",
    "settling_time", "log_dimensionless_jerk", "movement_window", "reach_metrics",
    "stability_conditions", "damping_bound",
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
    padded = np.concatenate([[0.0], s, [0.0]])   # a maximum at an end still counts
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


def movement_window(t, x, x_d, tol: float = 0.02) -> slice:
    """Samples from the start to the settling time (the whole record if it never settles).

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
    ts = settling_time(t, x, x_d, tol)
    end = t.size if not np.isfinite(ts) else int(np.searchsorted(t, ts)) + 1
    return slice(0, max(end, 3))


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
    integral = np.trapezoid(np.sum(a2 ** 2, axis=1), t)
    return float(-np.log(T ** 3 / vpk ** 2 * integral))


def reach_metrics(t, x, v, x_d, tol: float = 0.02, a=None) -> dict:
    """All the metrics of a reach, computed over its movement window.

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

    Returns
    -------
    dict
        ``straightness``, ``peak_to_mean``, ``accel_decel_ratio``, ``n_peaks``,
        ``settling_time`` (s), ``t_peak`` (s), ``v_peak`` (m/s), ``log_dimensionless_jerk``,
        ``final_error`` (m).
    """
    t, x, v = np.asarray(t, dtype=float), _path(x), np.asarray(v, dtype=float)
    w = movement_window(t, x, x_d, tol)
    s = np.hypot(v[:, 0], v[:, 1])
    i = int(np.argmax(s[w]))
    return {
        "straightness": straightness(x[w], x_d),
        "peak_to_mean": peak_to_mean_speed(t[w], s[w]),
        "accel_decel_ratio": accel_decel_ratio(t[w], s[w]),
        "n_peaks": speed_peaks(s[w]),
        "settling_time": settling_time(t, x, x_d, tol),
        "t_peak": float(t[w][i]),
        "v_peak": float(s[w][i]),
        "log_dimensionless_jerk": log_dimensionless_jerk(t[w], v[w], None if a is None else np.asarray(a)[w]),
        "final_error": float(np.hypot(*(x[-1] - np.asarray(x_d, dtype=float)))),
    }


def stability_conditions(arm, traj, k: float, C, x_d, gamma: float) -> dict:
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

    Returns
    -------
    dict
        ``lhs`` (array of ``K h + f`` of 2.8, W), ``holds_2_8`` (fraction of samples where
        it is >= 0), ``eig_min``/``eig_max`` (array of the extreme eigenvalues of
        ``2 I - K J C^-1 H C^-1 J^T``), ``b`` and ``a`` (their bounds over the trajectory;
        (2.9) holds with ``b > 0``).
    """
    C = np.diag(np.broadcast_to(np.asarray(C, dtype=float), (arm.n,)))
    Ci = np.linalg.inv(C)
    x_d = np.asarray(x_d, dtype=float)
    lhs, emin, emax = [], [], []
    for q, qd, x in zip(traj.q, traj.qd, traj.x):
        H, J = arm.mass_matrix(q), arm.jacobian(q)
        Hd, S = arm.mass_matrix_dot(q, qd), arm.skew_matrix(q, qd)
        Jd = arm.jacobian_dot(q, qd)
        dx = x - x_d
        h = (dx @ J @ Ci @ (-0.5 * Hd - S) @ qd - dx @ Jd @ Ci @ H @ qd
             - qd @ J.T @ J @ Ci @ H @ qd)                                    # (2.10)
        f = (qd @ (C - gamma / 2 * H - gamma * k / 4 * H) @ qd
             + k * dx @ (k * J @ Ci @ J.T - gamma * np.eye(2)
                         - gamma * J @ Ci @ H @ Ci @ J.T) @ dx)             # (2.11)
        lhs.append(k * h + f)
        ev = np.linalg.eigvalsh(2 * np.eye(2) - k * J @ Ci @ H @ Ci @ J.T)  # (2.9)
        emin.append(ev[0])
        emax.append(ev[-1])
    lhs_a, emin_a, emax_a = np.array(lhs), np.array(emin), np.array(emax)
    return {"lhs": lhs_a, "holds_2_8": float(np.mean(lhs_a >= 0)), "eig_min": emin_a,
            "eig_max": emax_a, "b": float(emin_a.min()), "a": float(emax_a.max())}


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
    gyro = np.array([(0.5 * arm.mass_matrix_dot(a, b) - arm.skew_matrix(a, b)) @ b
                     for a, b in zip(q, qd)])
    spring = np.array([arm.jacobian(a).T @ (x - x_d) for a, x in zip(q, traj.x)])
    r = (-Hq + Hq[0] + cumulative_trapezoid(gyro, t, axis=0, initial=0)
         - k * cumulative_trapezoid(spring, t, axis=0, initial=0))
    resid = float(np.abs((q - q[0]) @ Cm.T - r).max())
    need = np.full(n, np.nan)
    ok = np.ones(n, dtype=bool)
    for i in range(1, n):
        if q[0, i] > 0:
            need[i] = max(0.0, float(np.max(-r[:, i]))) / q[0, i]
            ok[i] = Cm[i, i] >= need[i]
    return {"c_required": need, "satisfied": ok[1:], "identity_residual": resid}
