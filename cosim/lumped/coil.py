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

With ``cell_flux = "armature"`` (a table with the ``psi_a`` column) the cells follow the
armature's flux ``phi_a`` instead of ``phi``, the leakage apart
(:mod:`cosim.lumped.coil_armature`); ``cell_flux = "coil"`` is the law above.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from . import coil_armature
from .coil_table import TableLaw
from .constants import MU0
from .eddy_cells import NO_EDDY, EddyCells
from .eddy_curve import EddyCurve

__all__ = ["CoilParams", "CELL_FLUX"]

#: What the eddy cells are driven by: the coil's total flux or the armature's flux.
CELL_FLUX = ("coil", "armature")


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
    cell_flux : {"coil", "armature"}
        The flux the cells follow: the coil's ``phi = psi / N`` (leakage included), or the
        armature's ``phi_a`` (needs a table ``law`` with its ``psi_a`` law, no ``curve``).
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
    cell_flux: str = "coil"

    def __post_init__(self):
        if self.cell_flux not in CELL_FLUX:
            raise ValueError(f"cell_flux = {self.cell_flux!r}: allowed {', '.join(CELL_FLUX)}")
        if self.armature:
            if self.law is None or self.law.arm is None:
                raise ValueError("cell_flux = 'armature' needs a table law with the psi_a column")
            if self.curve is not None:
                raise ValueError("cell_flux = 'armature' does not take an eddy-displacement curve")
            bad = self.law.negative_leakage()
            if bad is not None:
                from .coil_table import LEAKAGE_FLOOR

                raise ValueError(
                    f"cell_flux = 'armature': the table's leakage psi - psi_a is {100 * bad[2]:.3g} % of "
                    f"psi at x = {bad[0]:g} m, i = {bad[1]:g} A (allowed >= -{100 * LEAKAGE_FLOOR:g} %: "
                    "psi_a above psi)"
                )

    @property
    def armature(self) -> bool:
        """The cells follow the armature's flux (``cell_flux = "armature"``)."""
        return self.cell_flux == "armature"

    def state(self, phi: float, phik: np.ndarray, x: float) -> coil_armature.ArmatureState:
        """Current and armature flux with the cells on the armature's flux
        (:func:`cosim.lumped.coil_armature.solve`).

        Parameters
        ----------
        phi : float
            Main flux ``psi / N``, Wb.
        phik : ndarray
            Eddy-cell fluxes, Wb.
        x : float
            Gap (armature opening), m.
        """
        assert self.law is not None  # armature: a table law (__post_init__)
        return coil_armature.solve(self.law, self.N, self.eddy.R_e, self.N * phi, phik, x)

    def cell_drive(self, phi: float, phik: np.ndarray, x: float) -> float:
        """The flux the cells follow, Wb: ``phi``, or the armature's ``phi_a``.

        Parameters
        ----------
        phi : float
            Main flux, Wb.
        phik : ndarray
            Eddy-cell fluxes, Wb.
        x : float
            Gap (armature opening), m.
        """
        return self.state(phi, phik, x).phi_a if self.armature else phi

    def relaxed_cells(self, phi: float, x: float) -> float:
        """Cell flux of the DC state at main flux ``phi`` (Wb) and gap ``x`` (m): ``phi``,
        or the armature's flux with the cells relaxed, Wb.

        Parameters
        ----------
        phi : float
            Main flux, Wb.
        x : float
            Gap (armature opening), m.
        """
        if not self.armature:
            return phi
        assert self.law is not None
        return coil_armature.relaxed_flux(self.law, self.N, self.N * phi, x)

    def current_gradient(self, phi: float, phik: np.ndarray, x: float) -> tuple[float, np.ndarray, float]:
        """``(di/dphi, di/dphi_k, di/dx)`` of the coil current with the cells on the
        armature's flux (A/Wb, A/Wb per cell, A/m).

        Parameters
        ----------
        phi : float
            Main flux, Wb.
        phik : ndarray
            Eddy-cell fluxes, Wb.
        x : float
            Gap (armature opening), m.
        """
        assert self.law is not None
        return coil_armature.gradient(self.law, self.N, self.eddy.R_e, self.state(phi, phik, x), x)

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
        if self.armature:
            return self.state(phi, phik, x).i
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

    def force(self, phi: float, x: float = 0.0, phik: np.ndarray | None = None) -> float:
        """Magnetic attraction, N: ``phi^2/(2 mu0 A_eq)`` (5.17 with our sign) for the
        analytic law, ``-dW'/dx`` at the static current for a table; with the cells on
        the armature's flux ``-dW'_l/dx (x, i) - dW'_a/dx (x, i_a)``.

        Parameters
        ----------
        phi : float
            Main flux, Wb.
        x : float
            Gap (armature opening), m.
        phik : ndarray, optional
            Eddy-cell fluxes, Wb (read with ``cell_flux = "armature"`` only; ``None``: the
            cells relaxed, the DC state).
        """
        if self.armature and phik is not None:
            assert self.law is not None
            return coil_armature.force(self.law, self.state(phi, phik, x), x)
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
        if self.armature:
            assert self.law is not None
            st = self.state(phi, phik, x)
            return coil_armature.energy(self.law, self.N, self.eddy.R_e, st, phik, x)
        cells = 0.5 * float(np.sum(self.eddy.R_e * (phi - phik) ** 2))
        cells += 0.5 * self.eddy_reluctance(t) * phi**2
        if self.law is None:
            return 0.5 * self.reluctance(x) * phi**2 + cells
        return self.law.energy(x, self.N * phi) + cells

    def x_eddy(self, phi: float, phik: np.ndarray, t: float = 0.0, x: float | None = None) -> float:
        """Eddy-displacement (5.43): ``mu0 A_eq sum(theta_k) / phi``, m (0 where phi = 0),
        plus the curve's ``x_eddy(t)``; with the cells on the armature's flux
        ``mu0 A_eq sum(theta_k) / phi_a`` (0 where ``phi_a = 0``).

        Parameters
        ----------
        phi : float
            Main flux, Wb.
        phik : ndarray
            Eddy-cell fluxes, Wb.
        t : float
            Time from the start of the run, s (the eddy-displacement curve's).
        x : float, optional
            Gap, m (needed with ``cell_flux = "armature"``).
        """
        if self.armature:
            if x is None:
                raise ValueError("x_eddy with cell_flux = 'armature' needs the gap x")
            pa = self.state(phi, phik, x).phi_a
            return MU0 * self.A_eq * float(np.sum(self.eddy.R_e * (pa - phik))) / pa if pa else 0.0
        curve = 0.0 if self.curve is None else self.curve.value(t)
        if phi == 0.0:
            return curve
        return MU0 * self.A_eq * float(np.sum(self.eddy.R_e * (phi - phik))) / phi + curve
