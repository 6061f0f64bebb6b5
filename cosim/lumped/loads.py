"""External forces on the armature, ``F_ex(t)`` in N (> 0 pulls the armature away).

Four kinds (DESIGN.md): a step (lab weights), a bell-shaped pulse, a table from CSV and
the UL 1034 dynamic test ram. The ram is a 45.4 kg pendulum on cables of length
``cable_length`` pulled back horizontally by ``pullback`` and released onto a foam
buffer on the (held) door; the buffer is a Hertz-type contact
``F_b = k_b delta^n (1 + c_b d(delta)/dt)`` and the lock carries the share ``transfer``
of it (the hinges carry the rest).

The default buffer is derived, not tuned by hand: at the rated 35 in (0.889 m) pull-back
the 51 mm polystyrene buffer crushes by ``UL_CRUSH`` = 40 mm (80 % of its thickness) and
the lock sees the thesis's measured peak of 1400 N (Section 6.3.2). See
``docs/thesis-notes.md`` for the energy the stated geometry gives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from .constants import G
from .params import LoadParams

__all__ = [
    "G",
    "UL_PULLBACK",
    "UL_CRUSH",
    "UL_PEAK",
    "UL_BUFFER_N",
    "ram_speed",
    "ram_energy",
    "ul_buffer_defaults",
    "UL_BUFFER_K",
    "UL_TRANSFER",
    "RamImpact",
    "ram_impact",
]

UL_PULLBACK = 0.889  # 35 in, m (Section 6.3.2)
UL_CRUSH = 0.040  # buffer crush at the rated pull-back, m (51 mm thick buffer)
UL_PEAK = 1400.0  # peak force on the lock at the rated pull-back, N (Section 6.3.2)
UL_BUFFER_N = 1.5  # Hertz exponent of the buffer contact
UL_RAM_MASS = 45.4  # kg
UL_CABLE = 1.8  # m


def ram_speed(pullback: float, cable_length: float = UL_CABLE) -> float:
    """Speed of the ram at the bottom of its swing, m/s: ``sqrt(2 g h)`` with the drop
    ``h = L - sqrt(L^2 - d^2)`` of a pendulum of length L pulled back horizontally by d.

    Parameters
    ----------
    pullback : float
        Horizontal pull-back of the ram, m.
    cable_length : float
        Length of the pendulum's cables, m.

    Examples
    --------
    >>> round(ram_speed(0.889), 3)
    2.146
    """
    if not 0.0 < pullback < cable_length:
        raise ValueError(f"pullback {pullback} m must be in (0, cable_length = {cable_length} m)")
    h = cable_length - math.sqrt(cable_length**2 - pullback**2)
    return math.sqrt(2.0 * G * h)


def ram_energy(pullback: float, ram_mass: float = UL_RAM_MASS, cable_length: float = UL_CABLE) -> float:
    """Kinetic energy of the ram at impact, J.

    Parameters
    ----------
    pullback : float
        Horizontal pull-back of the ram, m.
    ram_mass : float
        Mass of the ram, kg.
    cable_length : float
        Length of the pendulum's cables, m.
    """
    return 0.5 * ram_mass * ram_speed(pullback, cable_length) ** 2


def ul_buffer_defaults(
    ram_mass: float = UL_RAM_MASS, cable_length: float = UL_CABLE, n: float = UL_BUFFER_N
) -> tuple[float, float]:
    """Buffer stiffness ``k_b`` (N/m^n) and lock share ``transfer`` that give the crush
    ``UL_CRUSH`` and the lock peak ``UL_PEAK`` at ``UL_PULLBACK`` (undamped buffer).

    With ``F_b = k delta^n`` the ram's energy E is stored at the largest crush
    ``delta_m``: ``E = k delta_m^(n+1)/(n+1)``, so ``k = (n+1) E / delta_m^(n+1)`` and the
    buffer peak is ``k delta_m^n``.

    Parameters
    ----------
    ram_mass : float
        Mass of the ram, kg.
    cable_length : float
        Length of the pendulum's cables, m.
    n : float
        Exponent of the buffer law ``F_b = k delta^n`` (-).
    """
    e = ram_energy(UL_PULLBACK, ram_mass, cable_length)
    k = (n + 1.0) * e / UL_CRUSH ** (n + 1.0)
    return k, UL_PEAK / (k * UL_CRUSH**n)


UL_BUFFER_K, UL_TRANSFER = ul_buffer_defaults()


@dataclass(frozen=True)
class RamImpact:
    """The ram-buffer contact solved once; ``F_ex(t)`` interpolates it.

    Attributes
    ----------
    t : ndarray
        Times from first contact, s.
    F_b : ndarray
        Buffer force, N.
    t_end : float
        Duration of contact, s.
    v0, energy : float
        Impact speed (m/s) and energy (J).
    """

    t: np.ndarray
    F_b: np.ndarray
    t_end: float
    v0: float
    energy: float


def ram_impact(
    pullback: float,
    ram_mass: float = UL_RAM_MASS,
    cable_length: float = UL_CABLE,
    k: float = UL_BUFFER_K,
    n: float = UL_BUFFER_N,
    c: float = 0.0,
    samples: int = 2001,
) -> RamImpact:
    """Integrate ``M d2(delta)/dt2 = -F_b(delta, d(delta)/dt)`` from first contact until the
    ram leaves the buffer (tight tolerances; the result is a smooth bell).

    Parameters
    ----------
    pullback : float
        Horizontal pull-back of the ram, m.
    ram_mass : float
        Mass of the ram, kg.
    cable_length : float
        Length of the pendulum's cables, m.
    k : float
        Buffer stiffness, N/m^n.
    n : float
        Exponent of the buffer law ``F_b = k delta^n (1 + c d(delta)/dt)`` (-).
    c : float
        Damping of the buffer, s/m.
    samples : int
        Points of the stored force curve.
    """
    v0 = ram_speed(pullback, cable_length)

    def force(d, w):
        return max(0.0, k * max(d, 0.0) ** n * (1.0 + c * w)) if d > 0 else 0.0

    def rhs(_t, y):
        return [y[1], -force(y[0], y[1]) / ram_mass]

    def left(_t, y):
        return y[0]

    left.terminal, left.direction = True, -1  # type: ignore[attr-defined]  # read by solve_ivp
    # the contact lasts a few (crush / speed); integrate far enough to see the release
    t_guess = 20.0 * UL_CRUSH / max(v0, 1e-9) + 1.0
    sol = solve_ivp(
        rhs,
        (0.0, t_guess),
        [1e-15, v0],
        events=left,
        rtol=1e-11,
        atol=[1e-14, 1e-12],
        dense_output=True,
        method="DOP853",
    )
    t_end = float(sol.t_events[0][0]) if sol.t_events[0].size else float(sol.t[-1])
    tt = np.linspace(0.0, t_end, samples)
    yy = sol.sol(tt)
    fb = np.array([force(d, w) for d, w in zip(yy[0], yy[1])])
    return RamImpact(tt, fb, t_end, v0, 0.5 * ram_mass * v0**2)


def _ram_function(sec: LoadParams):
    """``F_ex(t)`` of the UL 1034 ram described by a ``[load]`` section, with its dense
    solution (not an interpolation table) so both engines can be compared closely."""
    v0 = ram_speed(sec.pullback, sec.cable_length)
    k, n, c, mass, eta = sec.buffer_k, sec.buffer_n, sec.buffer_c, sec.ram_mass, sec.transfer

    def fb(d, w):
        return max(0.0, k * d**n * (1.0 + c * w)) if d > 0 else 0.0

    def rhs(_t, y):
        return [y[1], -fb(y[0], y[1]) / mass]

    def left(_t, y):
        return y[0]

    left.terminal, left.direction = True, -1  # type: ignore[attr-defined]  # read by solve_ivp
    sol = solve_ivp(
        rhs,
        (0.0, 1.0 + 40.0 * UL_CRUSH / v0),
        [0.0, v0],
        events=left,
        rtol=1e-12,
        atol=[1e-15, 1e-13],
        dense_output=True,
        method="DOP853",
    )
    t_end = float(sol.t_events[0][0]) if sol.t_events[0].size else float(sol.t[-1])
    t0 = sec.t_start

    def f(t):
        s = t - t0
        if s <= 0.0 or s >= t_end:
            return 0.0
        d, w = sol.sol(s)
        return eta * fb(d, w)

    return f, [t0, t0 + t_end]


def load_function(sec: LoadParams):
    """``(F_ex, breakpoints)`` of a ``[load]`` section: the force in N as a function of
    time in s, and the times where it is not smooth (integrators stop there)."""
    kind, t0 = sec.kind, sec.t_start
    if kind == "step":
        F = sec.F
        return (lambda t: F if t >= t0 else 0.0), [t0]
    if kind == "pulse":
        Fp, dur = sec.F_peak, sec.duration

        def f(t):
            s = (t - t0) / dur
            return Fp * math.sin(math.pi * s) ** 2 if 0.0 <= s <= 1.0 else 0.0

        return f, [t0, t0 + dur]
    if kind == "ul1034":
        return _ram_function(sec)
    if kind == "table":
        tab = np.loadtxt(sec.file, delimiter=",", skiprows=1, ndmin=2)
        tt, ff = tab[:, 0], tab[:, 1]
        return (lambda t: float(np.interp(t, tt, ff))), [float(v) for v in tt]
    raise ValueError(f"unknown load kind {kind!r}")
