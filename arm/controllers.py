"""Controllers of chapters 2-4: joint PD, Jacobian transpose (plain, with a second spring
toward the start-target line, active/abridged), the minimally-attended regulator in
continuous (ICMAR) and discrete (IDMAR) time, and two controllers of the thesis's
future work (section 4.3): a task-space minimally-attended regulator on the abridged
(passive-joint) arm and a controller that recruits the passive joint progressively.

Every controller has the interface :func:`arm.simulate.simulate` expects:
``torque(t, q, qd, a)`` (N m), ``n_aux`` controller states ``a`` with
``aux0(q, qd)`` and ``aux_rate(t, q, qd, a)``, and ``update_period`` (s, or None)
with ``update(t, q, qd, a)`` refreshing held quantities (LQR gains).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import expm, solve_continuous_are, solve_continuous_lyapunov, solve_discrete_are
from threadpoolctl import threadpool_limits

from .dynamics import PlanarArm
from .errors import ArmParameterError

__all__ = [
    "Controller",
    "JointPD",
    "JacobianTranspose",
    "ModifiedJacobianTranspose",
    "ActiveJacobianTranspose",
    "ICMAR",
    "IDMAR",
    "TaskICMAR",
    "RecruitingJacobianTranspose",
    "line_offset",
    "auxiliary_target",
    "smoothstep",
    "MAX_SCHEDULE_RATIO",
    "RICCATI",
    "RICCATI_RTOL",
    "riccati_backward",
    "STIFFNESS_FRAMES",
]


def _gain(name: str, value, size: int) -> np.ndarray:
    """A diagonal gain from a scalar or a list of ``size`` values (all > 0)."""
    v = np.asarray(value, dtype=float).reshape(-1)
    if v.size == 1:
        v = np.full(size, v[0])
    if v.size != size:
        raise ArmParameterError(f"{name} needs 1 or {size} values, got {v.size}")
    if not np.all(np.isfinite(v)) or np.any(v <= 0):
        raise ArmParameterError(f"{name} must be > 0, got {v.tolist()}")
    return np.diag(v)


def _damping(name: str, value, size: int) -> np.ndarray:
    v = np.asarray(value, dtype=float).reshape(-1)
    if v.size == 1:
        v = np.full(size, v[0])
    if v.size != size or not np.all(np.isfinite(v)) or np.any(v < 0):
        raise ArmParameterError(f"{name} needs 1 or {size} values >= 0, got {np.ravel(value).tolist()}")
    return np.diag(v)


def smoothstep(s):
    """``3 s^2 - 2 s^3`` clipped to [0, 1] (C1 ramp from 0 to 1).

    Parameters
    ----------
    s : float or array_like
        Ramp coordinate; 0 and below gives 0, 1 and above gives 1.
    """
    s = np.clip(s, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


class Controller:
    """Base class: stateless, no held quantities."""

    n_aux = 0
    update_period: float | None = None

    def aux0(self, q, qd):
        """Initial auxiliary states at the start of a reach (none by default).

        Parameters
        ----------
        q : ndarray
            Joint angles (relative), rad.
        qd : ndarray
            Joint velocities, rad/s.
        """
        return np.zeros(self.n_aux)

    def aux_rate(self, t, q, qd, a):
        """Time derivative of the auxiliary states (none by default).

        Parameters
        ----------
        t : float
            Time, s.
        q : ndarray
            Joint angles (relative), rad.
        qd : ndarray
            Joint velocities, rad/s.
        a : ndarray
            The controller's auxiliary states (``n_aux`` of them).
        """
        return np.zeros(self.n_aux)

    def update(self, t, q, qd, a) -> None:
        """Refresh held quantities (e.g. gains) every ``update_period`` s.

        Parameters
        ----------
        t : float
            Time, s.
        q : ndarray
            Joint angles (relative), rad.
        qd : ndarray
            Joint velocities, rad/s.
        a : ndarray
            The controller's auxiliary states (``n_aux`` of them).
        """
        pass

    def reset(self) -> None:
        """Forget held quantities before a new simulation."""

    def torque(self, t, q, qd, a) -> np.ndarray:  # pragma: no cover - abstract
        """Joint torques of the control law, N m.

        Parameters
        ----------
        t : float
            Time, s.
        q : ndarray
            Joint angles (relative), rad.
        qd : ndarray
            Joint velocities, rad/s.
        a : ndarray
            The controller's auxiliary states (``n_aux`` of them).
        """
        raise NotImplementedError


class JointPD(Controller):
    """Joint-space PD (4.26): ``u = -K (q - q_d) - C qd``.

    Parameters
    ----------
    q_d : array_like
        Target joint angles, rad.
    K : float or array_like
        Joint stiffness (diagonal), N m/rad.
    C : float or array_like
        Joint damping (diagonal), N m s/rad.
    """

    def __init__(self, q_d, K, C):
        self.q_d = np.asarray(q_d, dtype=float).reshape(-1)
        n = self.q_d.size
        self.K, self.C = _gain("K", K, n), _damping("C", C, n)

    def torque(self, t, q, qd, a):
        return -self.K @ (q - self.q_d) - self.C @ qd


class JacobianTranspose(Controller):
    """Jacobian transpose (2.1-2.2): ``u = -C qd - J^T K (x - x_d) + g(q)``.

    Parameters
    ----------
    arm : PlanarArm
    x_d : array_like
        Target point, m (checked to be reachable).
    K : float or array_like
        Task stiffness, a scalar or the 2 diagonal values, N/m.
    C : float or array_like
        Joint damping (diagonal, one value per joint), N m s/rad.
    """

    def __init__(self, arm: PlanarArm, x_d, K, C):
        self.arm = arm
        self.x_d = arm.check_reachable(x_d)
        self.K = _gain("K", K, 2)
        self.C = _damping("C", C, arm.n)

    def force(self, x) -> np.ndarray:
        """Task-space spring force, N.

        Parameters
        ----------
        x : ndarray
            End-effector position, m.
        """
        return -self.K @ (x - self.x_d)

    def torque(self, t, q, qd, a):
        x = self.arm.forward_kinematics(q)
        J = self.arm.jacobian(q)
        return J.T @ self.force(x) - self.C @ qd + self.arm.gravity_vector(q)


def line_offset(x, x0, x_d) -> np.ndarray:
    """Vector from the start-target line L1 to the point ``x`` (Appendix C, corrected).

    ``P_dn`` is the foot of the perpendicular L2 from the current point ``P = x`` on L1
    (L2 passes through P, not through P0 as C.4 prints); the returned ``Delta x^2 =
    P - P_dn = (I - e e^T)(x - x0)`` with ``e`` the unit vector from ``x0`` to ``x_d``.
    Its length is the distance of ``x`` to L1, m.

    Parameters
    ----------
    x : array_like
        Current point P, m.
    x0 : array_like
        Start point P0, m.
    x_d : array_like
        Target point P_d, m.

    Examples
    --------
    >>> line_offset([0.5, 1.0], [0.0, 0.0], [1.0, 0.0]).round(12).tolist()
    [0.0, 1.0]
    """
    x, x0, x_d = (np.asarray(v, dtype=float) for v in (x, x0, x_d))
    d = x_d - x0
    L = np.hypot(*d)
    if L == 0:
        raise ArmParameterError("the start and the target coincide: no line to follow")
    e = d / L
    r = x - x0
    return r - (r @ e) * e


class ModifiedJacobianTranspose(JacobianTranspose):
    """Jacobian transpose with a second spring toward the start-target line (2.36-2.37):

        u = -C qd - J^T k (w1 Delta x^1 + w2 Delta x^2),

    ``Delta x^1 = x - x_d``, ``Delta x^2`` from :func:`line_offset` and ``w1 + w2 = 1``
    (2.39). Since ``Delta x^2`` is the projection ``(I - e e^T)(x - x0)``, the torque is
    the exact gradient of ``k/2 (w1 |Delta x^1|^2 + w2 |Delta x^2|^2)``.

    Parameters
    ----------
    arm, x_d, C : see :class:`JacobianTranspose`
    k : float
        Stiffness, N/m; the thesis keeps ``k w1`` = 10 N/m for every ``w2``.
    w2 : float
        Weight of the line spring, 0 <= w2 < 1 (w2 = 0 is plain JT).
    x0 : array_like
        Start point of the line, m.
    """

    def __init__(self, arm: PlanarArm, x_d, k: float, w2: float, C, x0):
        if not 0.0 <= w2 < 1.0:
            raise ArmParameterError(f"w2 must be in [0, 1), got {w2!r}")
        super().__init__(arm, x_d, k, C)
        self.k, self.w1, self.w2 = float(k), 1.0 - w2, float(w2)
        self.x0 = np.asarray(x0, dtype=float).reshape(2)
        line_offset(self.x0, self.x0, self.x_d)  # start != target

    def force(self, x):
        d1 = x - self.x_d
        d2 = line_offset(x, self.x0, self.x_d)
        return -self.k * (self.w1 * d1 + self.w2 * d2)


def auxiliary_target(arm: PlanarArm, q, x_d, n_passive: int) -> tuple[np.ndarray, np.ndarray]:
    """End-effector and target in the auxiliary frame of the first active joint
    (3.1 and 3.6): returns ``(x*, x_d*)``, m.

    The frame sits on joint ``n_passive`` (0-based, the first active joint) with its x
    axis along link ``n_passive - 1``; ``x_d*`` moves with the passive joints.

    Parameters
    ----------
    arm : PlanarArm
    q : array_like
        Joint angles, rad.
    x_d : array_like
        Target in the base frame, m.
    n_passive : int
        Number of passive joints at the base (>= 1).
    """
    q = np.asarray(q, dtype=float)
    th = np.cumsum(q)
    l = arm.lengths
    rel = np.cumsum(q[n_passive:])
    xs = np.array([l[n_passive:] @ np.cos(rel), l[n_passive:] @ np.sin(rel)])
    phi = th[n_passive - 1]
    c, s = np.cos(phi), np.sin(phi)
    R = np.array([[c, s], [-s, c]])  # R_{-q_{1:n}}
    p = np.array([l[:n_passive] @ np.cos(th[:n_passive]), l[:n_passive] @ np.sin(th[:n_passive])])
    return xs, R @ (np.asarray(x_d, dtype=float) - p)


class ActiveJacobianTranspose(Controller):
    """Active (abridged) Jacobian transpose (3.1-3.8) for an arm whose first joints are
    passive: ``v = -[0; J*^T K Delta x*] - C qd`` on the actuated joints only, with
    ``Delta x* = x* - x_d*`` and the target ``x_d*`` moving with the passive joints (3.6).

    Parameters
    ----------
    arm : PlanarArm
        Its ``passive`` joints must be the first ones, ``0 .. n_p - 1``; their friction is
        part of the arm.
    x_d : array_like
        Target in the base frame, m.
    K : float or array_like
        Stiffness (scalar or 2 diagonal values), N/m.
    C : float or array_like
        Damping of the actuated joints, N m s/rad.
    stiffness_frame : {"auxiliary", "base"}
        Frame of K's axes. The thesis does not say; "auxiliary" (default, the results
        of docs/arm.md) applies K to ``Delta x*`` as (3.8) reads; "base" applies it to
        the base-frame error, ``R K R^T Delta x*``. The same for a scalar K.
    """

    def __init__(self, arm: PlanarArm, x_d, K, C, stiffness_frame: str = "auxiliary"):
        p = arm.passive
        if not p or sorted(p) != list(range(len(p))):
            raise ArmParameterError(
                f"the active-Jacobian controller needs the first joints passive, got passive = {list(p)}"
            )
        if stiffness_frame not in STIFFNESS_FRAMES:
            raise ArmParameterError(
                f"stiffness_frame must be one of {STIFFNESS_FRAMES}, got {stiffness_frame!r}"
            )
        self.arm, self.np_ = arm, len(p)
        self.x_d = arm.check_reachable(x_d)
        self.K = _gain("K", K, 2)
        self.C = _damping("C", C, arm.n - self.np_)
        self.stiffness_frame = stiffness_frame

    def stiffness(self, q) -> np.ndarray:
        """The stiffness acting on ``Delta x*`` at posture q, N/m: K itself
        ("auxiliary") or ``R K R^T`` with R the rotation into the auxiliary frame
        ("base": K's axes fixed to the base).

        Parameters
        ----------
        q : ndarray
            Joint angles (relative), rad.
        """
        if self.stiffness_frame == "auxiliary":
            return self.K
        phi = float(np.sum(np.asarray(q, dtype=float)[: self.np_]))
        c, s = np.cos(phi), np.sin(phi)
        R = np.array([[c, s], [-s, c]])
        return R @ self.K @ R.T

    def torque(self, t, q, qd, a):
        n0 = self.np_
        xs, xds = auxiliary_target(self.arm, q, self.x_d, n0)
        rel = np.cumsum(q[n0:])
        l = self.arm.lengths[n0:]
        Jt = np.vstack([-l * np.sin(rel), l * np.cos(rel)])
        Js = Jt @ np.tril(np.ones((rel.size, rel.size)))  # J* = dx*/dq* (3.2)
        u = np.zeros(self.arm.n)
        u[n0:] = -Js.T @ self.stiffness(q) @ (xs - xds) - self.C @ qd[n0:]
        return u + self.arm.gravity_vector(q)


#: frames of the active-Jacobian controller's stiffness axes
STIFFNESS_FRAMES = ("auxiliary", "base")


# ---------------------------------------------------------------- minimally attended
def _frozen_model(arm: PlanarArm, q, qd, D, Bsel):
    """Frozen-coefficient linearisation ``qdd = H^-1 (Bsel u - (C(q, qd) + D) qd)`` of the
    arm at the current state (4.16 with the damping of 4.28), as matrices of the state
    ``[q, qd]``: returns (A2, B2)."""
    n = arm.n
    Hinv = np.linalg.inv(arm.mass_matrix(q))
    A2 = np.zeros((2 * n, 2 * n))
    A2[:n, n:] = np.eye(n)
    A2[n:, n:] = -Hinv @ (arm.coriolis_matrix(q, qd) + D)
    B2 = np.vstack([np.zeros((n, Bsel.shape[1])), Hinv @ Bsel])
    return A2, B2


def _kleinman(A, B, Q, R, G, iters: int = 200, tol: float = 1e-9):
    """Newton-Kleinman iterations from a stabilising gain ``G``; None if they fail."""
    for _ in range(iters):
        Acl = A - B @ G
        try:
            P = solve_continuous_lyapunov(Acl.T, -(Q + G.T @ R @ G))
        except (ValueError, np.linalg.LinAlgError):
            return None
        G_new = np.linalg.solve(R, B.T @ P)
        if not np.all(np.isfinite(G_new)):
            return None
        if np.max(np.abs(G_new - G)) <= tol * max(1.0, np.max(np.abs(G_new))):
            # a stabilising solution has P >= 0; a diverged iteration does not
            return G_new if np.min(np.linalg.eigvalsh(0.5 * (P + P.T))) > -1e-9 * np.abs(P).max() else None
        G = G_new
    return None


def _lqr_gain(A, B, Q, R, G_prev=None):
    """Continuous LQR gain ``G = R^-1 B^T P`` of the Riccati equation
    ``A^T P + P A - P B R^-1 B^T P + Q = 0``.

    With a previous gain (the last update's, which stabilises the slightly changed model)
    Newton-Kleinman iterations (one Lyapunov equation each, quadratic convergence) are
    used; otherwise, or if they fail, the Schur method of
    :func:`scipy.linalg.solve_continuous_are`. The Schur method can call the pencil too
    ill-conditioned once the attention schedule has put ``Q`` and ``R`` many decades
    apart, which the iterations do not mind.
    """
    if G_prev is not None:
        G = _kleinman(A, B, Q, R, G_prev)
        if G is not None:
            return G
    try:
        P = solve_continuous_are(A, B, Q, R)
        G = np.linalg.solve(R, B.T @ P)
        if np.all(np.isfinite(G)):
            return G
    except (ValueError, np.linalg.LinAlgError):
        pass
    raise ArmParameterError(
        "the Riccati equation of the minimally-attended regulator has no "
        "stabilising solution; check K, R and C"
    )


#: how ICMAR/IDMAR compute their gain at each update: the algebraic Riccati equation of
#: the weights frozen at the update time ("frozen"), or the Riccati differential
#: (IDMAR: difference) equation of the time-varying weights integrated backward over a
#: horizon ("time-varying")
RICCATI = ("frozen", "time-varying")

#: relative tolerance of the time-varying ICMAR's Riccati integration (its gain then
#: agrees with rtol 1e-11 to about 1e-7 relative: tests/arm/test_arm_riccati.py)
RICCATI_RTOL = 1e-8


def riccati_backward(
    A, B, Q_of, R_of, horizon: float, P_end=None, rtol: float = 1e-10, atol: float = 1e-12
) -> np.ndarray:
    """``P(0)`` of the Riccati differential equation of a finite-horizon LQR,

        -dP/dt = A^T P + P A - P B R(t)^-1 B^T P + Q(t),   P(horizon) = P_end,

    integrated backward from ``t = horizon`` to 0 with :func:`scipy.integrate.solve_ivp`
    (Radau, implicit: the equation is stiff once ``Q/R`` is large).

    Parameters
    ----------
    A, B : array_like
        Linear plant ``dz/dt = A z + B v`` (held over the horizon).
    Q_of, R_of : callable
        ``Q(t)`` and ``R(t)`` for ``0 <= t <= horizon`` (symmetric, ``R`` positive definite).
    horizon : float
        Length of the horizon, s (> 0).
    P_end : array_like, optional
        Terminal weight (default zero).
    rtol, atol : float
        Solver tolerances (``atol`` relative to the largest entry of ``Q``).

    Returns
    -------
    ndarray
        ``P(0)``, symmetric.

    Examples
    --------
    A scalar integrator ``dz/dt = v`` with ``Q = R = 1`` has ``P(0) = tanh(horizon)``:

    >>> p = riccati_backward([[0.0]], [[1.0]], lambda t: np.eye(1), lambda t: np.eye(1), 2.0)
    >>> round(float(p[0, 0]), 8) == round(float(np.tanh(2.0)), 8)
    True
    """
    A, B = np.atleast_2d(np.asarray(A, dtype=float)), np.atleast_2d(np.asarray(B, dtype=float))
    nz = A.shape[0]
    if not horizon > 0:
        raise ArmParameterError(f"the Riccati horizon must be > 0 s, got {horizon!r}")
    P_end = np.zeros((nz, nz)) if P_end is None else np.asarray(P_end, dtype=float)
    scale = max(float(np.abs(Q_of(horizon)).max()), float(np.abs(Q_of(0.0)).max()), 1e-300)

    eye = np.eye(nz)

    def rhs(s, p):  # s = horizon - t runs forward
        P = p.reshape(nz, nz)
        BtP = B.T @ P
        return (A.T @ P + P @ A - BtP.T @ np.linalg.solve(R_of(horizon - s), BtP) + Q_of(horizon - s)).ravel()

    def jac(s, p):
        # d/dP of the right side is dP -> Acl^T dP + dP Acl, Acl = A - B R^-1 B^T P;
        # for row-major vec(M X N) = kron(M, N^T) vec(X)
        P = p.reshape(nz, nz)
        Acl = A - B @ np.linalg.solve(R_of(horizon - s), B.T @ P)
        return np.kron(Acl.T, eye) + np.kron(eye, Acl.T)

    # the implicit steps factor a (nz^2 x nz^2) matrix: small enough that a threaded BLAS
    # only loses time (25x on the shared 2-core machine)
    with threadpool_limits(1):
        sol = solve_ivp(
            rhs, (0.0, horizon), P_end.ravel(), method="Radau", jac=jac, rtol=rtol, atol=atol * scale
        )
    if not sol.success or not np.all(np.isfinite(sol.y[:, -1])):
        raise ArmParameterError(f"the Riccati differential equation failed: {sol.message}")
    P = sol.y[:, -1].reshape(nz, nz)
    return 0.5 * (P + P.T)


def _riccati_word(word: str) -> str:
    if word not in RICCATI:
        raise ArmParameterError(f"riccati must be one of {RICCATI}, got {word!r}")
    return word


def _augment_continuous(A2, B2):
    """Augmented system of (4.11)-(4.13): state ``z = [x, u]``, input ``v = du/dt``."""
    nx, m = B2.shape
    A = np.zeros((nx + m, nx + m))
    A[:nx, :nx], A[:nx, nx:] = A2, B2
    B = np.vstack([np.zeros((nx, m)), np.eye(m)])
    return A, B


def _attention(word: str) -> str:
    if word not in ("signed", "abs"):
        raise ArmParameterError(f"attention must be 'signed' or 'abs', got {word!r}")
    return word


#: largest ratio e^{2 alpha t} of the attention schedule; beyond it the weights are held
MAX_SCHEDULE_RATIO = 1e10


def _schedule_time(t: float, alpha: float) -> float:
    """Time used in the weights ``e^{+-alpha t}``: ``t`` until ``e^{2 alpha t}`` reaches
    :data:`MAX_SCHEDULE_RATIO`, then held (the Riccati equation loses double precision
    when Q and R are more than ~1e10 apart; at alpha = 5 this is t = 2.30 s, after the
    thesis's reaches have settled)."""
    if alpha <= 0:
        return t
    return min(t, np.log(MAX_SCHEDULE_RATIO) / (2 * alpha))


def _distance_weight(beta: float, dq, attention: str) -> np.ndarray:
    """``expm(beta diag(q - q_d))`` as printed ("signed"), or with ``|q - q_d|`` ("abs":
    the weight then falls as the joint nears its goal whatever the side it comes from)."""
    dq = np.asarray(dq, dtype=float)
    return expm(beta * np.diag(np.abs(dq) if attention == "abs" else dq))


class ICMAR(Controller):
    """Infinite-horizon continuous-time minimally-attended regulator (4.4-4.17, 4.28-4.29)
    for joint-space regulation.

    The torque ``u`` is a controller state; its rate ``v = du/dt`` minimises
    ``1/2 int (v^T R v + z^T Q z) dt`` for ``z = [q - q_d, qd, u]`` with

        R(t) = e^{-alpha t} expm(beta diag(q - q_d)) R*,   Q(t) = e^{alpha t} diag(K, 0, 0).

    Update rule (stated in docs/arm.md): every ``update_period`` the dynamics are
    linearised with frozen coefficients at the current state (``H(q)``, the Coriolis
    matrix ``C(q, qd)`` and the joint damping ``C_d`` of 4.28), the weights are
    evaluated at the current ``t`` and ``q``, the algebraic Riccati equation is solved
    and the gain ``G = R^-1 B^T P`` is held, ``v = -G z``, until the next update. The
    joint damping ``-C_d qd`` of 4.28 acts continuously.

    Parameters
    ----------
    arm : PlanarArm
    q_d : array_like
        Target joint angles, rad.
    K : array_like
        ``Q*`` joint block (4.29), one value per joint.
    C : array_like
        Joint damping appended to the dynamics (4.28), N m s/rad.
    R : array_like
        ``R*`` diagonal, one value per actuated joint.
    alpha, beta : float
        Attention adaptation rates, 1/s and 1/rad.
    update_period : float
        Gain update interval, s.
    attention : {"signed", "abs"}
        ``expm(beta diag(q - q_d))`` as the thesis prints it, or with ``|q - q_d|``.
    riccati : {"frozen", "time-varying"}
        "frozen" (default, the results of docs/arm.md): the algebraic Riccati equation
        of the weights at the update time. "time-varying": the Riccati differential
        equation of the weights ``Q(t + s), R(t + s)`` for ``0 <= s <= horizon`` (time
        factors running, distance factor and plant held at the update's values)
        integrated backward (:func:`riccati_backward`) from the algebraic solution of
        the weights at ``t + horizon``; the gain is ``R(t)^-1 B^T P(t)``.
    horizon : float
        Horizon of the time-varying Riccati equation, s.
    """

    n_aux = 0

    def __init__(
        self,
        arm: PlanarArm,
        q_d,
        K,
        C,
        R,
        alpha: float,
        beta: float,
        update_period: float = 0.01,
        attention: str = "signed",
        riccati: str = "frozen",
        horizon: float = 1.0,
    ):
        self.arm = arm
        self.attention = _attention(attention)
        self.riccati = _riccati_word(riccati)
        if not (np.isfinite(horizon) and horizon > 0):
            raise ArmParameterError(f"horizon must be > 0 s, got {horizon!r}")
        self.horizon = float(horizon)
        n = arm.n
        self.q_d = np.asarray(q_d, dtype=float).reshape(-1)
        if self.q_d.size != n:
            raise ArmParameterError(f"q_d needs {n} values, got {self.q_d.size}")
        self.Kq = _gain("K", K, n)
        self.Cd = _damping("C", C, n)
        self.act = list(arm.active)
        self.Bsel = np.eye(n)[:, self.act]
        self.Rstar = _gain("R", R, len(self.act))
        if alpha < 0 or beta < 0:
            raise ArmParameterError(f"alpha and beta must be >= 0, got {alpha!r}, {beta!r}")
        if not update_period > 0:
            raise ArmParameterError(f"update_period must be > 0, got {update_period!r}")
        self.alpha, self.beta, self.update_period = float(alpha), float(beta), float(update_period)
        self.n_aux = len(self.act)
        self.G = None
        self.G_end = None

    # weights and model at the current state --------------------------------------
    def weights(self, t, q):
        """``(Q, R)`` of the attention schedule at time t (s) and angles q (rad).

        Parameters
        ----------
        t : float
            Time, s.
        q : ndarray
            Joint angles (relative), rad.
        """
        n, m = self.arm.n, len(self.act)
        t = _schedule_time(t, self.alpha)
        dq = (np.asarray(q) - self.q_d)[self.act]
        R = np.exp(-self.alpha * t) * _distance_weight(self.beta, dq, self.attention) @ self.Rstar
        Q = np.zeros((2 * n + m, 2 * n + m))
        Q[:n, :n] = np.exp(self.alpha * t) * self.Kq
        return Q, R

    def model(self, q, qd):
        """Augmented linear model ``(A, B)`` at the current state.

        Parameters
        ----------
        q : ndarray
            Joint angles (relative), rad.
        qd : ndarray
            Joint velocities, rad/s.
        """
        A2, B2 = _frozen_model(self.arm, q, qd, self.Cd, self.Bsel)
        return _augment_continuous(A2, B2)

    def state(self, q, qd, a):
        """The regulator's state ``(q - q_d, qd, a)``.

        Parameters
        ----------
        q : ndarray
            Joint angles (relative), rad.
        qd : ndarray
            Joint velocities, rad/s.
        a : ndarray
            The controller's auxiliary states (``n_aux`` of them).
        """
        return np.concatenate([q - self.q_d, qd, a])

    def scaled_weights(self, t0, q):
        """``(Q_of, R_of)``: the weights at ``t0 + s`` (s >= 0, distance factor at q) as
        functions of s, both scaled by ``e^{-alpha t0}`` (only their ratio matters; the
        scaling keeps Q near its starred value).

        Parameters
        ----------
        t0 : float
            Time of the gain update, s.
        q : ndarray
            Joint angles (relative), rad (for the distance factor).
        """
        Q0, R0 = self.weights(0.0, q)
        s0 = _schedule_time(t0, self.alpha)

        def Q_of(s):
            return np.exp(self.alpha * (_schedule_time(t0 + s, self.alpha) - s0)) * Q0

        def R_of(s):
            return np.exp(-self.alpha * (_schedule_time(t0 + s, self.alpha) + s0)) * R0

        return Q_of, R_of

    def update(self, t, q, qd, a):
        A, B = self.model(q, qd)
        if self.riccati == "frozen":
            Q, R = self.weights(t, q)
            # only the ratio of Q to R matters: scale both by e^{-alpha t} for conditioning
            s = np.exp(-self.alpha * _schedule_time(t, self.alpha))
            self.G = _lqr_gain(A, B, Q * s, R * s, self.G)
            return
        Q_of, R_of = self.scaled_weights(t, q)
        G_end = _lqr_gain(A, B, Q_of(self.horizon), R_of(self.horizon), self.G_end)
        self.G_end = G_end
        P_end = solve_continuous_lyapunov(
            (A - B @ G_end).T, -(Q_of(self.horizon) + G_end.T @ R_of(self.horizon) @ G_end)
        )
        P = riccati_backward(
            A, B, Q_of, R_of, self.horizon, P_end, rtol=RICCATI_RTOL, atol=RICCATI_RTOL * 1e-2
        )
        self.G = np.linalg.solve(R_of(0.0), B.T @ P)

    def aux0(self, q, qd):
        return np.zeros(self.n_aux)

    def reset(self):
        self.G = None
        self.G_end = None

    def aux_rate(self, t, q, qd, a):
        return -self.G @ self.state(q, qd, a)

    def torque(self, t, q, qd, a):
        u = np.zeros(self.arm.n)
        u[self.act] = a
        return u - self.Cd @ qd + self.arm.gravity_vector(q)


class IDMAR(ICMAR):
    """Infinite-horizon discrete-time minimally-attended regulator (4.20-4.24).

    The torque is held constant over each sample ``T_s = update_period`` (zero-order
    hold). At sample k the frozen-coefficient model is discretised exactly (matrix
    exponential), augmented with the previous torque, ``zeta_k = [q_k - q_d, qd_k,
    u_{k-1}]``, input ``du_k = u_k - u_{k-1}``, and the discrete Riccati equation of the
    cost ``1/2 sum (du^T R du + x^T Q x)`` (4.21, the ``R_2`` term of 4.22) is solved;
    ``u_k = u_{k-1} - G zeta_k``. This carries the same cost as the thesis's
    ``z_k = [x_{k-1}, x_k]`` of (4.23)-(4.24) with a smaller state.

    With ``riccati = "time-varying"`` the discrete Riccati difference equation of the
    time-varying weights (samples ``t + k T_s``, k < N = horizon / T_s) is run backward
    from the algebraic solution of the weights at ``t + N T_s``; the gain uses its
    value at k = 1 (the exact discrete counterpart of :func:`riccati_backward`).
    """

    n_aux = 0

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.n_aux = 0
        self.u_hold = np.zeros(len(self.act))

    def reset(self):
        self.G = None
        self.u_hold = np.zeros(len(self.act))

    def update(self, t, q, qd, a):
        n, m, h = self.arm.n, len(self.act), self.update_period
        A2, B2 = _frozen_model(self.arm, q, qd, self.Cd, self.Bsel)
        nx = 2 * n
        E = np.zeros((nx + m, nx + m))
        E[:nx, :nx], E[:nx, nx:] = A2, B2
        Phi = expm(E * h)
        Ad, Bd = Phi[:nx, :nx], Phi[:nx, nx:]
        Az = np.block([[Ad, Bd], [np.zeros((m, nx)), np.eye(m)]])
        Bz = np.vstack([Bd, np.eye(m)])
        if self.riccati == "frozen":
            Q, R = self.weights(t, q)
            s = np.exp(-self.alpha * _schedule_time(t, self.alpha))
            Qd, Rd = Q * s * h, R * s / h  # rectangle rule of the integral cost
            P = solve_discrete_are(Az, Bz, Qd, Rd)
        else:
            # Riccati difference equation of the time-varying weights, backward over
            # N samples from the algebraic solution of the weights at t + N h
            Q_of, R_of = self.scaled_weights(t, q)
            N = max(1, int(round(self.horizon / h)))
            P = solve_discrete_are(Az, Bz, Q_of(N * h) * h, R_of(N * h) / h)
            for k in range(N - 1, 0, -1):
                Rk = R_of(k * h) / h
                BtPA = Bz.T @ P @ Az
                P = Q_of(k * h) * h + Az.T @ P @ Az - BtPA.T @ np.linalg.solve(Rk + Bz.T @ P @ Bz, BtPA)
                P = 0.5 * (P + P.T)
            Rd = R_of(0.0) / h
        G = np.linalg.solve(Rd + Bz.T @ P @ Bz, Bz.T @ P @ Az)
        zeta = np.concatenate([q - self.q_d, qd, self.u_hold])
        self.u_hold = self.u_hold - G @ zeta

    def aux_rate(self, t, q, qd, a):
        return np.zeros(0)

    def torque(self, t, q, qd, a):
        u = np.zeros(self.arm.n)
        u[self.act] = self.u_hold
        return u - self.Cd @ qd + self.arm.gravity_vector(q)


class TaskICMAR(Controller):
    """Task-space minimally-attended regulator on the abridged arm (future work 1 of
    section 4.3): only the actuated joints are attended.

    The passive joints cannot be regulated at all: with viscous friction the momentum
    of a passive cyclic joint obeys (3.15), ``H_1l qd^l + mu (q_1 - q_1(0)) = 0``, a
    conserved combination that no actuated torque changes, so a Riccati equation over
    the full state has no stabilising solution. Like the active-Jacobian controller,
    this regulator therefore works on the abridged dynamics of the actuated joints
    (passive joints frozen in its model: ``H_aa``, ``C_aa`` and the damping ``C``) and
    on the task error in the auxiliary frame of the first active joint (3.1-3.6),
    ``Delta x* = R Delta x``, ``J* = R J_a``. At each update it linearises the cost
    ``Delta x*^T K Delta x*`` (4.19) about the current posture through the nearest goal
    ``q_g = q_a - J*^+ Delta x*``, and solves the LQR of ``z = [q_a - q_g, qd_a, u_a]``,
    ``v = du_a/dt`` with

        Q = e^{alpha t} diag(J*^T K J* + eps tr(J*^T K J*) I, 0, 0),
        R = e^{-alpha t} expm(beta diag(q_a - q_g)) R*.

    On an arm without passive joints it is the full-model task-space ICMAR.

    Parameters
    ----------
    arm : PlanarArm
        Its passive joints, if any, must be the first ones.
    x_d : array_like
        Target, m.
    K : float or array_like
        Task weight (scalar or 2 diagonal values), N/m.
    C : array_like
        Damping of the actuated joints, N m s/rad.
    R : array_like
        ``R*`` of the actuated joints.
    alpha, beta, update_period : see :class:`ICMAR`
    eps : float
        Relative weight of the self-motion (keeps the Riccati equation well posed).
    attention : {"signed", "abs"}
        Distance weight of ``R`` (default "abs": attention grows near the goal).
    """

    def __init__(
        self,
        arm: PlanarArm,
        x_d,
        K,
        C,
        R,
        alpha,
        beta,
        update_period=0.01,
        eps: float = 1e-3,
        attention: str = "abs",
    ):
        self.attention = _attention(attention)
        p = arm.passive
        if p and sorted(p) != list(range(len(p))):
            raise ArmParameterError(f"the passive joints must be the first ones, got {list(p)}")
        self.arm, self.np_ = arm, len(p)
        self.act = list(arm.active)
        m = len(self.act)
        self.x_d = arm.check_reachable(x_d)
        self.K = _gain("K", K, 2)
        self.Cd = _damping("C", C, m)
        self.Rstar = _gain("R", R, m)
        if alpha < 0 or beta < 0:
            raise ArmParameterError(f"alpha and beta must be >= 0, got {alpha!r}, {beta!r}")
        if not update_period > 0:
            raise ArmParameterError(f"update_period must be > 0, got {update_period!r}")
        self.alpha, self.beta, self.update_period = float(alpha), float(beta), float(update_period)
        self.eps = float(eps)
        self.n_aux = m
        self.G = None
        self.q_g = None

    def reset(self):
        self.G = None
        self.q_g = None

    def _frame(self, q):
        """Rotation ``R_{-q_{1:n}}`` into the auxiliary frame (identity without passive joints)."""
        if not self.np_:
            return np.eye(2)
        phi = float(np.sum(q[: self.np_]))
        c, s = np.cos(phi), np.sin(phi)
        return np.array([[c, s], [-s, c]])

    def update(self, t, q, qd, a):
        arm, act, m = self.arm, self.act, len(self.act)
        Rot = self._frame(q)
        Js = Rot @ arm.jacobian(q)[:, act]
        dxs = Rot @ (arm.forward_kinematics(q) - self.x_d)
        self.q_g = q[act] - np.linalg.pinv(Js) @ dxs
        Qq = Js.T @ self.K @ Js
        Qq = Qq + self.eps * np.trace(Qq) * np.eye(m)
        H = arm.mass_matrix(q)[np.ix_(act, act)]
        Cc = arm.coriolis_matrix(q, qd)[np.ix_(act, act)]
        Hinv = np.linalg.inv(H)
        A2 = np.zeros((2 * m, 2 * m))
        A2[:m, m:] = np.eye(m)
        A2[m:, m:] = -Hinv @ (Cc + self.Cd)
        B2 = np.vstack([np.zeros((m, m)), Hinv])
        A, B = _augment_continuous(A2, B2)
        t = _schedule_time(t, self.alpha)
        R = (
            np.exp(-self.alpha * t)
            * _distance_weight(self.beta, q[act] - self.q_g, self.attention)
            @ self.Rstar
        )
        Q = np.zeros((3 * m, 3 * m))
        Q[:m, :m] = np.exp(self.alpha * t) * Qq
        s = np.exp(-self.alpha * t)
        self.G = _lqr_gain(A, B, Q * s, R * s, self.G)

    def aux_rate(self, t, q, qd, a):
        z = np.concatenate([q[self.act] - self.q_g, qd[self.act], a])
        return -self.G @ z

    def torque(self, t, q, qd, a):
        u = np.zeros(self.arm.n)
        u[self.act] = a - self.Cd @ qd[self.act]
        return u + self.arm.gravity_vector(q)


class RecruitingJacobianTranspose(Controller):
    """Progressive recruitment of joints (future work 2 of section 4.3).

    The arm's first joint has an actuator that is off far from the target: the
    controller starts as the active-Jacobian controller (joint 1 left to its friction)
    and blends into the plain Jacobian transpose as the end-effector nears the target,

        u = (1 - s) u_active + s u_JT,   s = smoothstep((d_on - d) / (d_on - d_full)),

    with ``d = |x - x_d| / |x0 - x_d|`` the remaining fraction of the reach.

    Parameters
    ----------
    arm : PlanarArm
        Fully actuated model (no passive joints) of the same arm.
    x_d, K : see :class:`ActiveJacobianTranspose`
    C : array_like
        Joint damping of the plain controller, one value per joint; its first value is
        the joint-1 friction ``mu``, which acts whether or not the joint is recruited.
    x0 : array_like
        Start point, m.
    d_on, d_full : float
        Remaining fractions at which recruiting starts and is complete (0 <= d_full <
        d_on <= 1).
    """

    def __init__(self, arm: PlanarArm, x_d, K, C, x0, d_on=0.5, d_full=0.1):
        if arm.passive:
            raise ArmParameterError("give the fully actuated arm; joint 1 is recruited")
        if not 0.0 <= d_full < d_on <= 1.0:
            raise ArmParameterError(f"need 0 <= d_full < d_on <= 1, got {d_full!r}, {d_on!r}")
        self.arm = arm
        self.jt = JacobianTranspose(arm, x_d, K, C)
        Cv = np.diag(self.jt.C)
        self.mu = Cv[0]
        shadow = PlanarArm(
            arm.lengths, arm.masses, arm.inertias, arm.com, arm.gravity, passive=(0,), friction=(self.mu,)
        )
        self.active_ctrl = ActiveJacobianTranspose(shadow, x_d, K, Cv[1:])
        self.x_d = self.jt.x_d
        self.L0 = float(np.hypot(*(np.asarray(x0, dtype=float) - self.x_d)))
        self.d_on, self.d_full = float(d_on), float(d_full)

    def share(self, q) -> float:
        """Recruitment ``s`` in [0, 1] at posture q.

        Parameters
        ----------
        q : ndarray
            Joint angles (relative), rad.
        """
        d = np.hypot(*(self.arm.forward_kinematics(q) - self.x_d)) / self.L0
        return float(smoothstep((self.d_on - d) / (self.d_on - self.d_full)))

    def torque(self, t, q, qd, a):
        s = self.share(q)
        ua = self.active_ctrl.torque(t, q, qd, a)
        ua[0] = -self.mu * qd[0]  # joint friction while not recruited
        return (1.0 - s) * ua + s * self.jt.torque(t, q, qd, a)
