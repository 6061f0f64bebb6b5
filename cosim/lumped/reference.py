"""The whole EM lock as one monolithic stiff ODE system with events (scipy).

This is the oracle of the FMUs: the same equations (docs/lumped-model.md) in one
integrator with tight tolerances, hybrid events handled exactly:

- mechanics: contact at the pole face, inelastic impact, release when ``F_ex > f_m``;
- circuit: stand-by -> activation at ``t_alarm + t_switch`` (direct, capacitor or
  inductor with its flux or energy junction) -> restoration at ``i >= i_safe``;
- detector: sampled every ``T_s`` exactly at ``k T_s`` (the integrator stops there).

Energies are integrated alongside (supply, ohmic, eddy, mechanical work of the magnetic
force) so every run carries its own energy balance.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from . import coil_armature
from .coil import CoilParams
from .constants import MU0
from .detector import Detector
from .hv_source import hv_dv, hv_limited, hv_power, hv_used, hv_voltage
from .loads import load_function
from .params import LockParams
from .ramp import ramp_metrics
from .recorder import Recorder

__all__ = ["Reference", "RunResult", "simulate", "junction_current"]

STANDBY, ACTIVATION, RESTORATION = 0, 1, 2
_EPS_T = 1e-13  # s; offset that puts a load breakpoint on the right side of a segment


@dataclass
class RunResult:
    """Result of one run: ``time`` (s), ``columns`` (name -> array, SI units),
    ``summary`` (scalar figures), ``events`` (time, text) in order.

    Attributes
    ----------
    time : ndarray
        Output times, s.
    columns : dict of str to ndarray
        Every output variable on ``time``, SI units.
    summary : dict
        Scalar figures of the run (``summary.json``).
    events : list of (float, str)
        Events in order: time (s) and text.
    """

    time: np.ndarray
    columns: dict[str, np.ndarray]
    summary: dict
    events: list = field(default_factory=list)


def junction_current(
    coil: CoilParams,
    phi: float,
    phik: np.ndarray,
    x: float,
    L_s: float,
    i_2: float,
    rule: str,
    t: float = 0.0,
) -> tuple[float, float]:
    """Flux ``phi'`` and common current ``i_a`` after joining the supplementary inductor.

    The eddy fluxes ``phik`` and the gap ``x`` do not jump, so the coil current is affine
    in ``phi``: ``N i = a phi - b`` with ``a = R_m + sum R_e``, ``b = sum R_e phi_k``.

    Parameters
    ----------
    coil : CoilParams
        The lumped coil.
    phi : float
        Main flux before the join, Wb.
    phik : ndarray
        Eddy-cell fluxes, Wb.
    x : float
        Gap, m.
    L_s : float
        Inductance of the supplementary inductor, H.
    i_2 : float
        Current of the supplementary inductor before the join, A.
    rule : {"flux", "energy"}
        ``"flux"``: ``N phi + L_s i_2 = N phi' + L_s i_a`` (physical);
        ``"energy"``: ``W(phi) + L_s i_2^2/2 = W(phi') + L_s i_a^2/2`` (thesis 5.65-5.68).
    t : float
        Time of the join from the start of the run, s (the eddy-displacement curve's).
    """
    if coil.law is not None:
        return _junction_table(coil, phi, phik, x, L_s, i_2, rule, t)
    N, Re = coil.N, coil.eddy.R_e
    a = coil.reluctance(x) + float(Re.sum()) + coil.eddy_reluctance(t)
    b = float(np.sum(Re * phik))
    cur = lambda p: (a * p - b) / N  # noqa: E731
    if rule == "flux":
        # N phi + L_s i_2 = N p + L_s (a p - b)/N
        p = (N * phi + L_s * i_2 + L_s * b / N) / (N + L_s * a / N)
        return p, cur(p)
    e0 = coil.magnetic_energy(phi, phik, x, t) + 0.5 * L_s * i_2**2
    g = lambda p: coil.magnetic_energy(p, phik, x, t) + 0.5 * L_s * cur(p) ** 2 - e0  # noqa: E731
    # g is a convex quadratic; the root with the larger flux carries the positive current
    lo = b / a  # zero current
    hi = max(abs(phi), lo) + 1e-12
    while g(hi) < 0:
        hi *= 2.0
    p = brentq(g, lo, hi, xtol=1e-18, rtol=1e-15, maxiter=500)
    return p, cur(p)


def _junction_table(coil: CoilParams, phi, phik, x, L_s, i_2, rule, t):
    """:func:`junction_current` for a table law: the coil current is monotone (not
    affine) in the flux, so both rules are solved by bracketing."""
    cur = lambda p: coil.current(p, phik, x, t)  # noqa: E731
    if rule == "flux":
        c0 = coil.N * phi + L_s * i_2
        g = lambda p: coil.N * p + L_s * cur(p) - c0  # noqa: E731
    else:
        e0 = coil.magnetic_energy(phi, phik, x, t) + 0.5 * L_s * i_2**2
        g = lambda p: coil.magnetic_energy(p, phik, x, t) + 0.5 * L_s * cur(p) ** 2 - e0  # noqa: E731
    # zero coil current at p0 (g < 0 there for both rules), then the root above it
    lo = brentq(cur, -abs(phi) - 1.0, abs(phi) + 1.0, xtol=1e-18, rtol=1e-15, maxiter=500)
    hi = max(abs(phi), abs(lo)) + 1e-9
    while g(hi) < 0:
        hi *= 2.0
    p = brentq(g, lo, hi, xtol=1e-18, rtol=1e-15, maxiter=500)
    return p, cur(p)


class Reference:
    """The monolithic lumped lock for one checked scenario (see :func:`simulate`).

    Parameters
    ----------
    p : LockParams
        The lock's parameters, SI units.
    """

    def __init__(self, p: LockParams):
        self.run = p.run
        self.coil = p.coil
        self.circuit = p.circuit
        self.detector = p.detector
        self.F_ex, self.breaks = load_function(p.load)
        self.ne = self.coil.n_eddy
        # state layout: phi, phi_k (ne), x, v, v_C, E_sup, E_ohm, E_eddy, W_mech, E_supp
        self.ix = 1 + self.ne
        self.iv, self.ic = self.ix + 1, self.ix + 2
        self.iq = self.ix + 3
        self.nstate = self.iq + 5
        c = p.circuit
        # the output capacitor of a limited high-voltage converter: one more state
        self.iu = None
        if hv_used(c) and hv_limited(c) and c.C_up > 0.0:
            self.iu, self.nstate = self.nstate, self.nstate + 1
        # the armature mount (rubber washer): the door side's opening and speed
        self.imt = None
        if p.load.mount_k > 0.0:
            self.imt, self.nstate = self.nstate, self.nstate + 2
        self.mount = (p.load.mount_k, p.load.mount_c, p.load.mount_m)
        self.released_at = math.nan  # time of the last release (the mount's washer force is
        # continuous: at the release instant it equals f_m, so do not re-contact there)
        # suppression element across the coil: V_sens >= -V_s while it conducts
        self.V_s = {"diode": c.V_f, "clamp": c.V_clamp}.get(c.suppression)
        self.clamp_on = False
        self.mode = STANDBY
        self.contact = True
        self._seg = (-math.inf, math.inf)  # present integration segment (load branch)
        self.det = Detector.from_params(p.detector, p.run.seed)

    # -- circuit ---------------------------------------------------------------------
    def drive(self, vC: float, i: float = 0.0, vu: float = 0.0) -> tuple[float, float, float, float]:
        """(V_th, R_th, L_th, V_source) the coil sees: the present mode's, or
        ``(-V_s, 0, 0, V_source)`` while the suppression element conducts.

        Parameters
        ----------
        vC : float
            Capacitor voltage, V (used by the capacitor activation only).
        i : float
            Coil current, A (a limited high-voltage converter folds back with it).
        vu : float
            Output capacitor voltage of the high-voltage converter, V.
        """
        V, R, L, Vs = self.source(vC, i, vu)
        if self.clamp_on:
            assert self.V_s is not None  # clamp_on is only set with a suppression element
            return -self.V_s, 0.0, 0.0, Vs
        return V, R, L, Vs

    def source_current(self, vC: float, i: float) -> float:
        """Current from the source (A): the coil's, or ``(V_th + V_s)/R_th`` while the
        suppression element conducts (it carries the rest).

        Parameters
        ----------
        vC : float
            Capacitor voltage, V (used by the capacitor activation only).
        i : float
            Coil current, A.
        """
        if not self.clamp_on:
            return i
        assert self.V_s is not None  # clamp_on is only set with a suppression element
        V, R, _, _ = self.source(vC)
        return (V + self.V_s) / R

    def source(self, vC: float, i: float = 0.0, vu: float = 0.0) -> tuple[float, float, float, float]:
        """(V_th, R_th, L_th, V_source) of the present mode.

        Parameters
        ----------
        vC : float
            Capacitor voltage, V (used by the capacitor activation only).
        i : float
            Coil current, A (a limited high-voltage converter folds back with it).
        vu : float
            Output capacitor voltage of the high-voltage converter, V.
        """
        c = self.circuit
        if self.mode == STANDBY:
            return c.V_sup, c.Z_x, 0.0, c.V_sup
        if self.mode == RESTORATION:
            return c.V_sup, c.R_on, 0.0, c.V_sup
        act = c.activation
        if act == "direct":
            return hv_voltage(c, i, vu), c.R_on + c.R_up, 0.0, c.V_up / c.eta_up
        if act == "capacitor":
            return hv_voltage(c, i, vu) - vC, c.R_on + c.R_up, 0.0, c.V_up / c.eta_up
        if act == "inductor":
            return c.V_sup, c.R_on + c.R_s, c.L_s, c.V_sup
        raise AssertionError(act)

    def supply_power(self, Vs: float, i_s: float, vu: float) -> float:
        """Power drawn from the supply, W: ``Vs i_s``, or the limited high-voltage
        converter's input during activation (:func:`~cosim.lumped.hv_source.hv_power`).

        Parameters
        ----------
        Vs : float
            Source voltage of the present mode, V.
        i_s : float
            Current from the source, A.
        vu : float
            Output capacitor voltage of the high-voltage converter, V.
        """
        c = self.circuit
        if self.mode == ACTIVATION and hv_used(c) and hv_limited(c):
            return hv_power(c, i_s, vu)
        return Vs * i_s

    # -- dynamics --------------------------------------------------------------------
    def force_ex(self, t: float) -> float:
        """``F_ex`` on the branch of the present segment: a segment ends at a load
        breakpoint, so its end uses the left limit and its start the right limit.

        Parameters
        ----------
        t : float
            Time, s.
        """
        lo, hi = self._seg
        return self.F_ex(min(max(t, lo + _EPS_T), hi - _EPS_T))

    def arm_force(self, t: float, y: np.ndarray, right: bool = False) -> float:
        """External force on the armature, N: ``F_ex`` (:meth:`force_ex`, or its right
        limit at ``t``), or with the mount the washer's ``k (x_d - x) + c (v_d - v)``.

        Parameters
        ----------
        t : float
            Time, s.
        y : ndarray
            State (see :meth:`derivatives`).
        right : bool
            The right limit of ``F_ex`` at ``t`` (after an event) instead of the segment's.
        """
        if self.imt is None:
            return self.F_ex(t + _EPS_T) if right else self.force_ex(t)
        k, c, _ = self.mount
        return k * (y[self.imt] - y[self.ix]) + c * (y[self.imt + 1] - y[self.iv])

    def settle_contact(self, t: float, y: np.ndarray) -> np.ndarray:
        """Make the contact flag consistent with the forces just after ``t``.

        Parameters
        ----------
        t : float
            Time, s.
        y : ndarray
            State: ``phi``, ``phi_k``, ``x``, ``v``, ``v_C`` and the energy integrals (SI).
        """
        f_m = self.coil.force(y[0], y[self.ix], y[1 : 1 + self.ne])
        f_ex = self.arm_force(t, y, right=True)
        if self.contact and f_ex > f_m:
            self.contact = False
        elif (
            not self.contact
            and y[self.ix] <= 0.0
            and y[self.iv] <= 0.0
            and f_ex <= f_m
            and not (self.imt is not None and t == self.released_at)
        ):
            self.contact = True
            y = y.copy()
            y[self.ix] = y[self.iv] = 0.0
        return y

    def settle_clamp(self, y: np.ndarray) -> str | None:
        """Make the suppression element's state consistent with the present mode's
        source (a mode change moves ``V_th``, ``R_th`` at once, with no crossing for the
        integrator's events to find): it conducts iff ``V_th - R_th i + V_s < 0`` with
        ``R_th > 0``, in a band of 1e-9 of ``|V_th| + V_s`` kept as it is (at the state of
        a turn-on or turn-off event the margin is 0 to the root's rounding, of either
        sign: the event decides). Returns ``"clamp on"``/``"clamp off"`` when it
        switched, else None.

        Parameters
        ----------
        y : ndarray
            State (see :meth:`derivatives`).
        """
        if self.V_s is None:
            return None
        V, R, _, _ = self.source(y[self.ic])
        i = self.coil.current(y[0], y[1 : 1 + self.ne], y[self.ix])
        margin = V - R * i + self.V_s
        band = 1e-9 * (abs(V) + self.V_s)
        on = R > 0.0 and (margin < -band or (self.clamp_on and margin <= band))
        if on == self.clamp_on:
            return None
        self.clamp_on = on
        return "clamp on" if on else "clamp off"

    def derivatives(self, t: float, y: np.ndarray) -> np.ndarray:
        """Right-hand side of the state equations in the present mode and contact.

        Parameters
        ----------
        t : float
            Time, s.
        y : ndarray
            State: ``phi``, ``phi_k``, ``x``, ``v``, ``v_C`` and the energy integrals (SI).
        """
        coil, ne = self.coil, self.ne
        phi, phik = y[0], y[1 : 1 + ne]
        x, v, vC = y[self.ix], y[self.iv], y[self.ic]
        i, th, f_m = self.coil_terms(t, phi, phik, x)
        R_ed = coil.eddy_reluctance(t)  # the curve's (5.44)
        vu = y[self.iu] if self.iu is not None else 0.0
        V, R, L, Vs = self.drive(vC, i, vu)
        dphik = th / coil.eddy.G_e if ne else th
        if self.contact:
            dx = dv = 0.0
        else:
            dx = v
            dv = (self.arm_force(t, y) - f_m) / coil.m
        if L == 0.0:
            dphi = (V - (R + coil.R_c) * i) / coil.N
        else:
            dphi = self.flux_rate(t, phi, phik, x, dphik, dx, V - (R + coil.R_c) * i, L)
        dvC = (
            i / self.circuit.C
            if (self.mode == ACTIVATION and self.circuit.activation == "capacitor")
            else 0.0
        )
        out = np.empty_like(y)
        out[0] = dphi
        out[1 : 1 + ne] = dphik
        out[self.ix], out[self.iv], out[self.ic] = dx, dv, dvC
        q = self.iq
        i_s = self.source_current(vC, i)
        R_src = self.source(vC, i, vu)[1] if self.clamp_on else R
        out[q] = self.supply_power(Vs, i_s, vu)
        if self.iu is not None:
            out[self.iu] = hv_dv(self.circuit, vu, i) if self.mode == ACTIVATION else 0.0
        if self.imt is not None:  # the door side: m_d dv_d/dt = F_ex(t) - F_w
            out[self.imt] = y[self.imt + 1]
            out[self.imt + 1] = (self.force_ex(t) - self.arm_force(t, y)) / self.mount[2]
        out[q + 1] = coil.R_c * i * i + R_src * i_s * i_s  # ohmic loss
        out[q + 4] = self.V_s * (i - i_s) if self.clamp_on else 0.0  # suppression
        # eddy loss; with a curve its MMF's power R_eddy phi dphi/dt (continuous where the
        # curve's slope jumps): the summary's E_eddy takes off the energy 5.44's reluctance
        # stores, R_eddy phi^2/2 (in W_mag), leaving the curve's work -int f_e dx_eddy
        out[q + 2] = (float(np.sum(th * dphik)) if ne else 0.0) + R_ed * phi * dphi
        out[q + 3] = -f_m * v  # power to the armature
        return out

    def coil_terms(self, t: float, phi: float, phik: np.ndarray, x: float) -> tuple[float, np.ndarray, float]:
        """``(i, theta_k, f_m)`` of the coil: current (A), cell MMFs (A) and attraction (N).

        Parameters
        ----------
        t : float
            Time, s (the eddy-displacement curve's).
        phi : float
            Main flux, Wb.
        phik : ndarray
            Eddy-cell fluxes, Wb.
        x : float
            Gap, m.
        """
        coil = self.coil
        if coil.armature:  # the cells on the armature's flux: one solve for all three
            assert coil.law is not None
            st = coil.state(phi, phik, x)
            return st.i, coil.eddy.R_e * (st.phi_a - phik), coil_armature.force(coil.law, st, x)
        th = coil.eddy.R_e * (phi - phik)
        i = (coil.static_mmf(phi, x) + th.sum() + coil.eddy_reluctance(t) * phi) / coil.N
        return i, th, coil.force(phi, x)

    def flux_rate(
        self,
        t: float,
        phi: float,
        phik: np.ndarray,
        x: float,
        dphik: np.ndarray,
        dx: float,
        e: float,
        L: float,
    ) -> float:
        """``dphi/dt`` (Wb/s) of ``N dphi + L di = e dt`` with a series inductance ``L`` (H):
        ``di = a dphi + b`` through the coil law's gradient.

        Parameters
        ----------
        t : float
            Time, s.
        phi : float
            Main flux, Wb.
        phik, dphik : ndarray
            Eddy-cell fluxes (Wb) and their rates (Wb/s).
        x, dx : float
            Gap (m) and its rate (m/s).
        e : float
            ``V - (R + R_c) i``, V.
        L : float
            Series inductance, H.
        """
        coil = self.coil
        R_ed, dR_ed = coil.eddy_reluctance(t), coil.eddy_slope(t)
        if coil.armature:
            d_phi, d_phik, d_x = coil.current_gradient(phi, phik, x)
            a, b = d_phi, d_x * dx + float(d_phik @ dphik)
        elif coil.law is None:  # N dphi + L di = V - R i, di = (a dphi + phi dx/(mu0 A) - sum R_e dphik)/N
            a = (coil.reluctance(x) + coil.eddy.R_e.sum() + R_ed) / coil.N
            b = (phi * (dx / (MU0 * coil.A_eq) + dR_ed) - float(np.sum(coil.eddy.R_e * dphik))) / coil.N
        else:  # the same with the table's static MMF gradient
            g_phi, g_x = coil.mmf_gradient(phi, x)
            a = (g_phi + coil.eddy.R_e.sum() + R_ed) / coil.N
            b = (g_x * dx + phi * dR_ed - float(np.sum(coil.eddy.R_e * dphik))) / coil.N
        return (e - L * b) / (coil.N + L * a)

    def algebraic(self, t: float, y: np.ndarray) -> dict:
        """Output variables of one state (names as in results.csv).

        Parameters
        ----------
        t : float
            Time, s.

        y : ndarray
            State (see :meth:`derivatives`).
        """
        coil, ne = self.coil, self.ne
        phi, phik, x = y[0], y[1 : 1 + ne], y[self.ix]
        i = coil.current(phi, phik, x, t)
        vu = y[self.iu] if self.iu is not None else 0.0
        V, R, L, Vs = self.drive(y[self.ic], i, vu)
        if L == 0.0:
            v_sens = V - R * i
        else:
            dy = self.derivatives(t, y)
            v_sens = coil.R_c * i + coil.N * dy[0]
        return {
            "i": i,
            "V_sens": v_sens,
            "x": x,
            "v": y[self.iv],
            "f_m": coil.force(phi, x, phik),
            "phi": phi,
            "psi": coil.N * phi,
            "x_eddy": coil.x_eddy(phi, phik, t, x),
            "F_ex": self.F_ex(t) if self.imt is None else self.arm_force(t, y),
            "v_C": y[self.ic],
            "P_supply": self.supply_power(Vs, self.source_current(y[self.ic], i), vu),
            "W_mag": coil.magnetic_energy(phi, phik, x, t),
        }

    # -- events ----------------------------------------------------------------------
    def _events(self):
        ev = []
        if self.contact:

            def release(t, y):
                return self.arm_force(t, y) - self.coil.force(y[0], y[self.ix], y[1 : 1 + self.ne])

            release.terminal, release.direction = True, 1
            release.kind = "release"
            ev.append(release)
        else:

            def impact(t, y):
                return y[self.ix]

            impact.terminal, impact.direction = True, -1
            impact.kind = "impact"
            ev.append(impact)
        if self.V_s is not None:
            ev.append(self._clamp_event())
        if self.mode == ACTIVATION:

            def safe(t, y):
                return self.restore_margin(y, t)

            safe.terminal, safe.direction = True, 1
            safe.kind = "safe"
            ev.append(safe)
        return ev

    def _clamp_event(self):
        """Turn-on (``V_sens + V_s`` falls through 0) or turn-off (the element's current
        falls through 0) of the suppression element."""
        coil = self.coil

        def cur(t, y):
            return coil.current(y[0], y[1 : 1 + self.ne], y[self.ix], t)

        if self.clamp_on:

            def clamp_off(t, y):
                return cur(t, y) - self.source_current(y[self.ic], cur(t, y))

            ev = clamp_off
        else:

            def clamp_on(t, y):
                V, R, _, _ = self.source(y[self.ic])
                return V - R * cur(t, y) + self.V_s

            ev = clamp_on
        ev.terminal, ev.direction, ev.kind = True, -1, ev.__name__
        return ev

    def restore_margin(self, y: np.ndarray, t: float = 0.0) -> float:
        """Positive once activation may end: ``i - i_safe`` (``restore = "current"``) or
        ``(psi - L(0) i_safe)/L(0)`` (``restore = "flux"``), A.

        Parameters
        ----------
        y : ndarray
            State (see :meth:`derivatives`).
        t : float
            Time, s (the eddy-displacement curve's).
        """
        i_safe = self.circuit.i_safe
        if self.circuit.restore == "flux":
            L0 = self.coil.inductance(0.0, i_safe)
            return (self.coil.N * y[0] - L0 * i_safe) / L0
        return self.coil.current(y[0], y[1 : 1 + self.ne], y[self.ix], t) - i_safe

    def initial_state(self) -> np.ndarray:
        """State at t = 0 (stand-by steady state or zero, per ``run.initial``)."""
        y = np.zeros(self.nstate)
        if self.run.initial == "standby":
            i_sb = self.circuit.V_sup / (self.coil.R_c + self.circuit.Z_x)
            y[0] = self.coil.flux_for_current(i_sb, 0.0)
            y[1 : 1 + self.ne] = self.coil.relaxed_cells(y[0], 0.0)
        if self.iu is not None:
            y[self.iu] = self.circuit.V_up
        f0 = self.F_ex(0.0) if self.imt is None else self.arm_force(0.0, y)
        self.contact = f0 <= self.coil.force(y[0], 0.0)
        return y


#: results.csv columns of the reference, in order
COLUMNS = (
    "i",
    "V_sens",
    "psi",
    "phi",
    "x",
    "v",
    "f_m",
    "x_eddy",
    "F_ex",
    "mode",
    "alarm",
    "g",
    "P_supply",
    "E_supply",
    "W_mag",
    "v_C",
)


def simulate(
    p: LockParams, rtol: float = 1e-10, method: str = "Radau", progress: Callable[[float], None] | None = None
) -> RunResult:
    """Run the monolithic reference.

    Parameters
    ----------
    p : LockParams
        The lock: run, coil (eddy cells resolved), circuit, detector and load.
    rtol : float
        Relative tolerance of the integrator (absolute tolerances are scaled to the
        stand-by state).
    method : str
        ``solve_ivp`` method for the stiff system.
    progress : callable, optional
        Called with the fraction of the run done (0..1) now and then.

    Returns
    -------
    RunResult
        ``results.csv`` columns and ``summary.json`` figures (``interrupted`` is True
        when Ctrl-C stopped the run: the result then holds the rows done).
    """
    run = _Run(Reference(p), rtol, method, progress)
    y = run.m.initial_state()
    run.curve_w0 = 0.5 * run.m.coil.eddy_reluctance(0.0) * y[0] ** 2
    t = 0.0
    with run.rec.guard():
        y = run.discrete_at(t, y)
        while t < run.T - 1e-15:
            t, y = run.segment(t, y)
        run.rec.until(run.T, lambda tt: run.row(tt, y), inclusive=True)
        run.x_max = max(run.x_max, float(y[run.m.ix]))
    return RunResult(run.rec.times(), run.rec.columns(), run.summary(t, y), run.events)


class _Run:
    """The state of one reference run between events: the model, the recorder, the
    detector's next sample, the pending activation and the books of the run."""

    def __init__(self, m: Reference, rtol: float, method: str, progress):
        self.m, self.rtol, self.method = m, rtol, method
        self.circuit, det = m.circuit, m.detector
        self.T = m.run.stop_time
        self.rec = Recorder.on_times(COLUMNS, self.T, m.run.output_interval, progress)
        self.atol = self.tolerances()
        self.events: list = []
        self.spark = 0.0
        self.t_act: float | None = None
        self.t_safe: float | None = None
        self.i_restore: float | None = None  # coil current when restoration bypasses L_s
        self.t_on: float | None = None  # time activation started
        self.restore_cause: str | None = None  # "margin" or "t_act_max" (the fallback)
        self.T_s = det.T_s
        self.k_next = 0 if det.method != "none" else None
        self.breaks = sorted(b for b in m.breaks if 0 < b < self.T)
        self.x_max = 0.0
        self.curve_w0 = 0.0  # energy of the curve's reluctance at the start, J
        if self.circuit.t_trigger is not None and self.circuit.activation != "none":
            self.t_act = float(self.circuit.t_trigger)

    def tolerances(self) -> np.ndarray:
        """Absolute tolerances of the state, scaled to the stand-by flux."""
        m, circ, rtol = self.m, self.circuit, self.rtol
        y = m.initial_state()
        phi_scale = max(abs(y[0]), m.coil.flux_for_current(circ.V_sup / m.coil.R_c, 0.0) * 1e-2)
        atol = np.full(m.nstate, 1e-12)
        atol[: 1 + m.ne] = phi_scale * rtol * 1e-2
        atol[m.ix], atol[m.iv], atol[m.ic] = 1e-13, 1e-11, 1e-9
        atol[m.iq :] = 1e-12
        if m.iu is not None:
            atol[m.iu] = 1e-9
        if m.imt is not None:
            atol[m.imt], atol[m.imt + 1] = 1e-13, 1e-11
        return atol

    def row(self, t: float, y: np.ndarray) -> dict:
        """The recorded values of state ``y`` at ``t``."""
        m = self.m
        a = m.algebraic(t, y)
        a.update(E_supply=y[m.iq], mode=m.mode, alarm=float(m.det.alarm), g=m.det.g)
        return a

    def discrete_at(self, t: float, y: np.ndarray) -> np.ndarray:
        """Sample and switch at time t (in that order); returns the possibly new state."""
        m, circ = self.m, self.circuit
        if self.k_next is not None and abs(t - self.k_next * self.T_s) <= 1e-12 * max(1.0, t):
            was = m.det.alarm
            m.det.sample(self.k_next, m.algebraic(t, y)["V_sens"])
            if m.det.alarm and not was:
                self.events.append((t, "alarm"))
                if circ.activation != "none" and self.t_act is None:
                    self.t_act = t + circ.t_switch + circ.t_relay
            self.k_next += 1
        if self.t_act is not None and m.mode == STANDBY and t >= self.t_act - 1e-12 * max(1.0, t):
            y = self.activate(t, y)
        elif m.mode == ACTIVATION and t >= self.t_timeout() - 1e-12 * max(1.0, t):
            self.restore(t, y, "t_act_max")
        return y

    def t_timeout(self) -> float:
        """End of the longest activation allowed (``circuit.t_act_max`` after it began), s."""
        return np.inf if self.t_on is None else self.t_on + self.circuit.t_act_max

    def restore(self, t: float, y: np.ndarray, cause: str) -> None:
        """Enter restoration at ``t``: the margin was reached or ``t_act_max`` passed."""
        m = self.m
        m.mode = RESTORATION
        self.t_safe, self.restore_cause = t, cause
        self.i_restore = m.coil.current(y[0], y[1 : 1 + m.ne], y[m.ix], t)
        self.events.append((t, "restoration" if cause == "margin" else "restoration (t_act_max)"))

    def activate(self, t: float, y: np.ndarray) -> np.ndarray:
        """Enter activation at ``t`` (capacitor charge, inductor join), and restoration
        at once if the margin is reached already."""
        m, circ = self.m, self.circuit
        m.mode = ACTIVATION
        self.t_on = t
        self.events.append((t, "activation"))
        if m.iu is not None:  # the converter's output capacitor, charged
            y = y.copy()
            y[m.iu] = circ.V_up
        if circ.activation == "capacitor":
            y = y.copy()
            y[m.ic] = circ.V_C0
        elif circ.activation == "inductor":
            y = y.copy()
            phik, x = y[1 : 1 + m.ne], y[m.ix]
            e_before = m.coil.magnetic_energy(y[0], phik, x, t) + 0.5 * circ.L_s * circ.i_2**2
            p, ia = junction_current(m.coil, y[0], phik, x, circ.L_s, circ.i_2, circ.junction, t)
            y[m.iq + 2] += 0.5 * m.coil.eddy_reluctance(t) * (p**2 - y[0] ** 2)  # int R_eddy phi dphi
            y[0] = p
            self.spark += e_before - (m.coil.magnetic_energy(p, phik, x, t) + 0.5 * circ.L_s * ia**2)
        if m.restore_margin(y, t) >= 0.0:
            self.restore(t, y, "margin")
        return y

    def segment(self, t: float, y: np.ndarray) -> tuple[float, np.ndarray]:
        """Integrate from ``t`` to the next sample, breakpoint, activation or event;
        record the grid instants passed and return the new time and state."""
        m = self.m
        cands = [self.T] + [b for b in self.breaks if b > t + 1e-15]
        if self.k_next is not None:
            cands.append(self.k_next * self.T_s)
        if self.t_act is not None and m.mode == STANDBY:
            cands.append(self.t_act)
        if m.mode == ACTIVATION and self.t_timeout() > t + 1e-15:
            cands.append(self.t_timeout())
        t_next = min(cands)
        y = m.settle_contact(t, y)
        switched = m.settle_clamp(y)
        if switched:
            self.events.append((t, switched))
        m._seg = (t, t_next)
        evs = m._events()
        sol = solve_ivp(
            m.derivatives,
            (t, t_next),
            y,
            method=self.method,
            rtol=self.rtol,
            atol=self.atol,
            events=evs,
            dense_output=True,
        )
        if sol.status == -1:
            raise RuntimeError(f"integration failed at t = {t}: {sol.message}")
        hit = [(te[0], e) for te, e in zip(sol.t_events, evs) if te.size]
        if hit:
            te, e = min(hit, key=lambda h: h[0])
            ye = sol.sol(te)
            self.rec.until(te, lambda tt: self.row(tt, sol.sol(tt)))
            self.x_max = max(self.x_max, float(np.max(sol.y[m.ix])) if sol.y.size else 0.0, float(ye[m.ix]))
            t, y = float(te), ye.copy()
            self.event(e.kind, t, y)
            return t, y
        self.rec.until(t_next, lambda tt: self.row(tt, sol.sol(tt)))
        self.x_max = max(self.x_max, float(np.max(sol.y[m.ix])))
        t, y = float(t_next), sol.y[:, -1].copy()
        return t, self.discrete_at(t, y)

    def event(self, kind: str, t: float, y: np.ndarray) -> None:
        """Apply a state event found by the integrator at ``t`` (``y`` in place)."""
        m = self.m
        if kind == "impact":
            y[m.ix], y[m.iv] = 0.0, 0.0
            m.contact = m.arm_force(t, y, right=True) <= m.coil.force(y[0], 0.0, y[1 : 1 + m.ne])
            self.events.append((t, "impact" + (", contact" if m.contact else "")))
        elif kind == "release":
            m.contact = False
            m.released_at = t
            self.events.append((t, "release"))
        elif kind in ("clamp_on", "clamp_off"):
            m.clamp_on = kind == "clamp_on"
            self.events.append((t, kind.replace("_", " ")))
        elif kind == "safe":
            self.restore(t, y, "margin")

    def summary(self, t: float, y: np.ndarray) -> dict:
        """The figures of the run (summary.json), with its energy books."""
        m, circ, run = self.m, self.circuit, self.m.run
        events = self.events
        t_safe = self.t_safe
        if t_safe is None:
            t_safe = next((te for te, s in events if s == "restoration"), None)
        i_sb = circ.V_sup / (m.coil.R_c + circ.Z_x)
        q = m.iq
        W = self.rec.columns()["W_mag"]
        summary: dict[str, Any] = {
            "t_detect": m.det.t_alarm if m.det.alarm else None,
            "t_activate": next((te for te, s in events if s == "activation"), None),
            "t_safe": t_safe,
            "restore_cause": self.restore_cause,
            "x_max": self.x_max,
            "x_final": float(y[m.ix]),
            "held": bool(m.contact and self.x_max < run.x_fail),
            "i_sb": i_sb,
            "V_sb": m.coil.R_c * i_sb,
            "P_standby": circ.V_sup * i_sb,
            "i_max": float(np.nanmax(self.rec.columns()["i"])),
            "f_m_standby": m.coil.force(m.coil.flux_for_current(i_sb, 0.0), 0.0),
            "E_supply": float(y[q]),
            "E_ohm": float(y[q + 1]),
            "E_eddy": float(y[q + 2]) - (0.5 * m.coil.eddy_reluctance(t) * y[0] ** 2 - self.curve_w0),
            "W_mech": float(y[q + 3]),
            "E_suppression": float(y[q + 4]),
            "E_spark": self.spark,
            "W_mag_change": float(W[-1]) - float(W[0]),
            "seed": run.seed,
        }
        summary["energy_residual"] = (
            summary["E_supply"]
            - summary["E_ohm"]
            - summary["E_eddy"]
            - self.stored_change(summary, y)
            - summary["W_mech"]
            - self.spark
            - summary["E_suppression"]
        )
        cols = self.rec.columns()
        summary.update(
            ramp_metrics(
                self.rec.times(), cols["i"], cols["f_m"], cols["F_ex"], summary["t_activate"], circ.i_n
            )
        )
        if self.rec.interrupted:  # the figures of the part done, up to the last row
            summary.update(interrupted=True, t_end=float(self.rec.times()[-1]))
        return summary

    def stored_change(self, summary: dict, y: np.ndarray) -> float:
        """Energy stored in the coil, the capacitor and the supplementary inductor since
        the start, J (``summary`` gets ``E_capacitor_change``)."""
        m, circ = self.m, self.circuit
        cap = 0.0  # energy stored in the activation capacitor since it was connected
        if circ.activation == "capacitor" and summary["t_activate"] is not None:
            cap = 0.5 * circ.C * (y[m.ic] ** 2 - circ.V_C0**2)
        summary["E_capacitor_change"] = cap
        stored = summary["W_mag_change"] + cap
        if circ.activation == "inductor" and summary["t_activate"] is not None:
            # energy the supplementary inductor gave up while in the loop: it joined with i_2
            # and leaves (bypassed) with the current it carries at restoration
            i_end = (
                self.i_restore
                if self.i_restore is not None
                else m.coil.current(y[0], y[1 : 1 + m.ne], y[m.ix], m.run.stop_time)
            )
            stored += 0.5 * circ.L_s * (i_end**2 - circ.i_2**2)
        return stored
