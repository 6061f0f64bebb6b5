"""Parameters and algebraic relations of the lumped coil (docs/lumped-model.md).

Shared by the monolithic reference, the calibration and the figures; pure functions of the state.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .constants import MU0
from .eddy_cells import NO_EDDY, EddyCells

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
    """

    N: float
    A_eq: float
    l: float
    x0: float
    R_c: float
    m: float
    eddy: EddyCells = NO_EDDY

    @property
    def n_eddy(self) -> int:
        return int(self.eddy.R_e.size)

    def reluctance(self, x: float) -> float:
        """Gap + core reluctance ``R_m(x) = (l + x0 + x)/(mu0 A_eq)``, A/Wb."""
        return (self.l + self.x0 + x) / (MU0 * self.A_eq)

    def inductance(self, x: float) -> float:
        """Static inductance ``N^2 / R_m(x)`` (5.11), H."""
        return self.N**2 / self.reluctance(x)

    def current(self, phi: float, phik: np.ndarray, x: float) -> float:
        """Coil current from the MMF balance, A."""
        return (self.reluctance(x) * phi + float(np.sum(self.eddy.R_e * (phi - phik)))) / self.N

    def flux_for_current(self, i: float, x: float) -> float:
        """DC flux (eddy cells relaxed) that carries current ``i``, Wb."""
        return self.N * i / self.reluctance(x)

    def force(self, phi: float) -> float:
        """Magnetic attraction ``phi^2/(2 mu0 A_eq)`` (5.17 with our sign), N."""
        return phi * phi / (2.0 * MU0 * self.A_eq)

    def magnetic_energy(self, phi: float, phik: np.ndarray, x: float) -> float:
        """Stored magnetic energy, J."""
        return 0.5 * self.reluctance(x) * phi**2 + 0.5 * float(np.sum(self.eddy.R_e * (phi - phik) ** 2))

    def x_eddy(self, phi: float, phik: np.ndarray) -> float:
        """Eddy-displacement (5.43): ``mu0 A_eq sum(theta_k) / phi``, m (0 where phi = 0)."""
        if phi == 0.0:
            return 0.0
        return MU0 * self.A_eq * float(np.sum(self.eddy.R_e * (phi - phik))) / phi
