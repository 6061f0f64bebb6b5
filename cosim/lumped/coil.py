"""Parameters and algebraic relations of the lumped coil (docs/lumped-model.md).

Shared by the monolithic reference, the calibration and the figures; pure functions of the state.

Two static magnetic laws: the analytic reluctance ``R_m(x) = (l + x0 + x)/(mu0 A_eq)``
(``law = None``, the default) or a FEM table (:class:`~cosim.lumped.coil_table.TableLaw`:
flux linkage ``psi(x, i)`` with leakage, fringing and saturation, force from the same
co-energy). The eddy cells sit on the gap-plus-armature branch in both:
``N i = N i_s(N phi, x) + sum_k R_e[k] (phi - phi_k)``, with ``i_s`` the static current
of the law (``R_m(x) phi / N`` for the analytic one). Instead of the cells, an
eddy-displacement curve (:class:`~cosim.lumped.eddy_curve.EddyCurve`, the thesis's 5.44)
adds ``R_eddy(t) phi`` there, ``R_eddy(t) = x_eddy(t) / (mu0 A_eq)``; the methods that
depend on it take the time ``t`` (s from the start of the run).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .coil_table import TableLaw
from .constants import MU0
from .eddy_cells import NO_EDDY, EddyCells
from .eddy_curve import EddyCurve

__all__ = ["CoilParams"]


@dataclass(frozen=True)
class CoilParams:
    """Lumped coil and armature.

    Parameters
    ----------
    N : float
        Turns.
    A_eq : float
        Equivalent cross-section (5.7), m^2.
    l : float
        Equivalent core length (5.8), m.
    x0 : float
        Residual gap, m.
    R_c : float
        Coil resistance, ohm.
    m : float
        Moving mass (armature plus any door mass moving with it), kg.
    eddy : EddyCells
        Foster eddy cells (empty for none).
    law : TableLaw, optional
        Static magnetic law from a FEM table (``None``: the analytic reluctance; ``l``,
        ``x0`` and ``A_eq`` then enter only ``x_eddy``).
    curve : EddyCurve, optional
        Eddy-displacement ``x_eddy(t)`` replayed (``coil.eddy = "curve"``, 5.44): the
        series reluctance ``x_eddy(t) / (mu0 A_eq)``; ``None``: none (the cells, if any).
    """

    N: float
    A_eq: float
    l: float
    x0: float
    R_c: float
    m: float
    eddy: EddyCells = NO_EDDY
    law: TableLaw | None = None
    curve: EddyCurve | None = None

    @property
    def n_eddy(self) -> int:
        return int(self.eddy.R_e.size)

    def eddy_reluctance(self, t: float) -> float:
        """Series reluctance of the eddy-displacement curve, ``x_eddy(t) / (mu0 A_eq)``,
        A/Wb (0 without a curve).

        Parameters
        ----------
        t : float
            Time from the start of the run, s.
        """
        return 0.0 if self.curve is None else self.curve.value(t) / (MU0 * self.A_eq)

    def eddy_slope(self, t: float) -> float:
        """``d R_eddy / dt`` of the curve, A/(Wb s) (0 without a curve).

        Parameters
        ----------
        t : float
            Time from the start of the run, s.
        """
        return 0.0 if self.curve is None else self.curve.slope(t) / (MU0 * self.A_eq)

    def reluctance(self, x: float) -> float:
        """Gap + core reluctance ``R_m(x) = (l + x0 + x)/(mu0 A_eq)``, A/Wb.

        Parameters
        ----------
        x : float
            Gap (armature opening), m.
        """
        return (self.l + self.x0 + x) / (MU0 * self.A_eq)

    def inductance(self, x: float, i: float = 0.0) -> float:
        """Static (secant) inductance ``psi / i``, H: ``N^2 / R_m(x)`` (5.11) for the
        analytic law, ``psi(x, i) / i`` for a table (its small-signal value at ``i = 0``).

        Parameters
        ----------
        x : float
            Gap (armature opening), m.
        i : float
            Coil current, A.
        """
        if self.law is None:
            return self.N**2 / self.reluctance(x)
        if i == 0.0:
            return self.law.derivatives(x, 0.0)[0]
        return self.law.psi(x, i) / i

    def static_mmf(self, phi: float, x: float) -> float:
        """MMF ``N i_s`` (A) the static law needs for the flux ``phi`` (Wb) at gap ``x``.

        Parameters
        ----------
        phi : float
            Main flux, Wb.
        x : float
            Gap (armature opening), m.
        """
        if self.law is None:
            return self.reluctance(x) * phi
        return self.N * self.law.current(x, self.N * phi)

    def mmf_gradient(self, phi: float, x: float) -> tuple[float, float]:
        """``(d(N i_s)/dphi, d(N i_s)/dx)`` (A/Wb, A/m) of the static law.

        Parameters
        ----------
        phi : float
            Main flux, Wb.
        x : float
            Gap (armature opening), m.
        """
        if self.law is None:
            return self.reluctance(x), phi / (MU0 * self.A_eq)
        i = self.law.current(x, self.N * phi)
        dpsi_di, dpsi_dx = self.law.derivatives(x, i)
        return self.N**2 / dpsi_di, -self.N * dpsi_dx / dpsi_di

    def current(self, phi: float, phik: np.ndarray, x: float, t: float = 0.0) -> float:
        """Coil current from the MMF balance, A.

        Parameters
        ----------
        phi : float
            Main flux, Wb.
        phik : ndarray
            Eddy-cell fluxes, Wb.
        x : float
            Gap (armature opening), m.
        t : float
            Time from the start of the run, s (the eddy-displacement curve's).
        """
        eddy = float(np.sum(self.eddy.R_e * (phi - phik))) + self.eddy_reluctance(t) * phi
        if self.law is None:
            return (self.reluctance(x) * phi + eddy) / self.N
        return (self.static_mmf(phi, x) + eddy) / self.N

    def flux_for_current(self, i: float, x: float, t: float = 0.0) -> float:
        """DC flux (eddy cells relaxed, the curve at ``t``) that carries current ``i``, Wb.

        Parameters
        ----------
        i : float
            Coil current, A.
        x : float
            Gap (armature opening), m.
        t : float
            Time from the start of the run, s (the eddy-displacement curve's).
        """
        R_e = self.eddy_reluctance(t)
        if self.law is None:
            return self.N * i / (self.reluctance(x) + R_e)
        p = self.law.psi(x, i) / self.N
        if R_e == 0.0 or i == 0.0:
            return p

        # N i = N i_s(N phi, x) + R_e phi, increasing in phi while the branch's total
        # reluctance is positive: between 0 and the static flux p for R_e > 0, beyond p else
        def g(f):
            return (self.static_mmf(f, x) + R_e * f - self.N * i) * np.sign(i)

        lo, hi = (0.0, p) if R_e > 0 else (p, 2.0 * p)
        while g(hi) < 0:
            hi *= 2.0
        return float(brentq(g, min(lo, hi), max(lo, hi), xtol=1e-18, rtol=1e-15, maxiter=500))

    def force(self, phi: float, x: float = 0.0) -> float:
        """Magnetic attraction, N: ``phi^2/(2 mu0 A_eq)`` (5.17 with our sign) for the
        analytic law, ``-dW'/dx`` at the static current for a table.

        Parameters
        ----------
        phi : float
            Main flux, Wb.
        x : float
            Gap (armature opening), m.
        """
        if self.law is None:
            return phi * phi / (2.0 * MU0 * self.A_eq)
        return self.law.force(x, self.law.current(x, self.N * phi))

    def magnetic_energy(self, phi: float, phik: np.ndarray, x: float, t: float = 0.0) -> float:
        """Stored magnetic energy, J (with a curve: ``R_eddy(t) phi^2 / 2`` more, the energy
        of 5.44's total reluctance).

        Parameters
        ----------
        phi : float
            Main flux, Wb.
        phik : ndarray
            Eddy-cell fluxes, Wb.
        x : float
            Gap (armature opening), m.
        t : float
            Time from the start of the run, s (the eddy-displacement curve's).
        """
        cells = 0.5 * float(np.sum(self.eddy.R_e * (phi - phik) ** 2))
        cells += 0.5 * self.eddy_reluctance(t) * phi**2
        if self.law is None:
            return 0.5 * self.reluctance(x) * phi**2 + cells
        return self.law.energy(x, self.N * phi) + cells

    def x_eddy(self, phi: float, phik: np.ndarray, t: float = 0.0) -> float:
        """Eddy-displacement (5.43): ``mu0 A_eq sum(theta_k) / phi``, m (0 where phi = 0),
        plus the curve's ``x_eddy(t)``.

        Parameters
        ----------
        phi : float
            Main flux, Wb.
        phik : ndarray
            Eddy-cell fluxes, Wb.
        t : float
            Time from the start of the run, s (the eddy-displacement curve's).
        """
        curve = 0.0 if self.curve is None else self.curve.value(t)
        if phi == 0.0:
            return curve
        return MU0 * self.A_eq * float(np.sum(self.eddy.R_e * (phi - phik))) / phi + curve
