"""Actuator realism around any controller of :mod:`arm.controllers`: torque saturation,
a controller sample time (zero-order hold) and sensor noise. Each is a wrapper, off
unless used, so the thesis's figures stay as they are.
"""

from __future__ import annotations

import numpy as np

from .errors import ArmParameterError

__all__ = ["Saturated", "Sampled", "NoisySensors"]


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
        """Joint torques of ``inner``, each clipped to ``[-u_max, u_max]``, N m.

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
            raise ArmParameterError(
                "a sample time applies to controllers without states or gain "
                "updates of their own (use idmar for the minimally-attended regulator)"
            )
        if not (np.isfinite(period) and period > 0):
            raise ArmParameterError(f"the sample time must be > 0 s, got {period!r}")
        self.update_period = float(period)
        self.u: np.ndarray | None = None

    def update(self, t, q, qd, a) -> None:
        """Sample: compute and hold the torque of ``inner`` at this state.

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
        self.u = np.asarray(self.inner.torque(t, q, qd, a), dtype=float).copy()

    def reset(self) -> None:
        """Forget the held torque (and the held quantities of ``inner``)."""
        super().reset()
        self.u = None

    def torque(self, t, q, qd, a):
        """The torque held since the last sample, N m.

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
        return self.u


class NoisySensors(_Wrapper):
    """The controller sees ``q + n_q`` and ``qd + n_qd``: Gaussian noise of standard
    deviations ``sigma_q`` (rad) and ``sigma_qd`` (rad/s), drawn afresh every ``period``
    and held in between (a sensor sampled at ``1/period``), reproducible from ``seed``
    (the draw of sample k depends only on ``(seed, k)``, so the integrator may evaluate
    any time in any order).

    Parameters
    ----------
    inner : object
        A controller; if it updates held quantities, ``period`` must be its
        ``update_period`` (its updates then see the noisy state too).
    sigma_q, sigma_qd : float
        Noise standard deviations, rad and rad/s (>= 0).
    period : float
        Sensor sample time, s (> 0).
    seed : int
        Seed of the noise.
    """

    def __init__(self, inner, sigma_q: float, sigma_qd: float, period: float, seed: int = 0):
        super().__init__(inner)
        if not (np.isfinite(period) and period > 0):
            raise ArmParameterError(f"the sensor period must be > 0 s, got {period!r}")
        if self.update_period and abs(self.update_period - period) > 1e-12 * period:
            raise ArmParameterError(
                f"the sensor period must equal the controller's update period "
                f"{self.update_period:g} s, got {period!r}"
            )
        if not (sigma_q >= 0 and sigma_qd >= 0):
            raise ArmParameterError(f"sigma_q and sigma_qd must be >= 0, got {sigma_q!r}, {sigma_qd!r}")
        self.sigma_q, self.sigma_qd = float(sigma_q), float(sigma_qd)
        self.period, self.seed = float(period), int(seed)
        self.update_period = self.period

    def noise(self, t: float, n: int) -> tuple[np.ndarray, np.ndarray]:
        """The noise ``(n_q, n_qd)`` held at time t (s) for n joints.

        Parameters
        ----------
        t : float
            Time, s.
        n : int
            Number of joints.

        Returns
        -------
        n_q, n_qd : ndarray
            Angle noise (rad) and velocity noise (rad/s), ``n`` each.
        """
        k = int(np.floor(t / self.period + 1e-9))
        z = np.random.default_rng([self.seed, k]).standard_normal(2 * n)
        return self.sigma_q * z[:n], self.sigma_qd * z[n:]

    def _seen(self, t, q, qd):
        nq, nqd = self.noise(t, np.asarray(q).size)
        return q + nq, qd + nqd

    def update(self, t, q, qd, a) -> None:
        """The update of ``inner`` at the noisy state.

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
        self.inner.update(t, *self._seen(t, q, qd), a)

    def aux_rate(self, t, q, qd, a):
        """The auxiliary-state rate of ``inner`` at the noisy state.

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
        return self.inner.aux_rate(t, *self._seen(t, q, qd), a)

    def torque(self, t, q, qd, a):
        """Joint torques of ``inner`` at the noisy state, N m.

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
        return self.inner.torque(t, *self._seen(t, q, qd), a)
