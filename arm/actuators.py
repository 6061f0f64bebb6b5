"""Actuator realism around any controller of :mod:`arm.controllers`: torque saturation
and a controller sample time (zero-order hold). Each is a wrapper, off unless used, so
the thesis's figures stay as they are.
"""

from __future__ import annotations

import numpy as np

from .errors import ArmParameterError

__all__ = ["Saturated", "Sampled"]


class _Wrapper:
    """Passes the controller interface of :func:`arm.simulate.simulate` through."""

    def __init__(self, inner):
        self.inner = inner
        self.n_aux = int(getattr(inner, "n_aux", 0))
        self.update_period = getattr(inner, "update_period", None)

    def aux0(self, q, qd):
        return self.inner.aux0(q, qd)

    def aux_rate(self, t, q, qd, a):
        return self.inner.aux_rate(t, q, qd, a)

    def update(self, t, q, qd, a) -> None:
        self.inner.update(t, q, qd, a)

    def reset(self) -> None:
        if hasattr(self.inner, "reset"):
            self.inner.reset()


class Saturated(_Wrapper):
    """Clip each joint torque of ``inner`` to ``[-u_max, u_max]``.

    Parameters
    ----------
    inner : object
        A controller.
    u_max : float or array_like
        Torque limit per joint (or one for all), N m (> 0).

    Examples
    --------
    >>> from arm.controllers import JointPD
    >>> Saturated(JointPD([1.0, 0.0], 10.0, 0.0), 2.0).torque(0.0, np.zeros(2), np.zeros(2), None).tolist()
    [2.0, 0.0]
    """

    def __init__(self, inner, u_max):
        super().__init__(inner)
        u = np.asarray(u_max, dtype=float).reshape(-1)
        if u.size == 0 or not np.all(np.isfinite(u)) or np.any(u <= 0):
            raise ArmParameterError(f"u_max must be > 0, got {np.ravel(u_max).tolist()}")
        self.u_max = u

    def torque(self, t, q, qd, a):
        return np.clip(self.inner.torque(t, q, qd, a), -self.u_max, self.u_max)


class Sampled(_Wrapper):
    """Run ``inner`` at a sample time: the torque is computed from the state at
    ``t = k * period`` and held until the next sample (zero-order hold).

    Only for controllers without states or held quantities of their own (joint PD and
    the Jacobian transpose family); IDMAR is the sampled minimally-attended regulator.

    Parameters
    ----------
    inner : object
        A controller with ``n_aux == 0`` and no ``update_period``.
    period : float
        Sample time, s (> 0; a multiple of the simulation's output interval).
    """

    def __init__(self, inner, period: float):
        super().__init__(inner)
        if self.n_aux or self.update_period:
            raise ArmParameterError("a sample time applies to controllers without states or gain "
                                    "updates of their own (use idmar for the minimally-attended regulator)")
        if not (np.isfinite(period) and period > 0):
            raise ArmParameterError(f"the sample time must be > 0 s, got {period!r}")
        self.update_period = float(period)
        self.u = None

    def update(self, t, q, qd, a) -> None:
        self.u = np.asarray(self.inner.torque(t, q, qd, a), dtype=float).copy()

    def reset(self) -> None:
        super().reset()
        self.u = None

    def torque(self, t, q, qd, a):
        return self.u
