"""Foster eddy cells of the lumped coil (docs/lumped-model.md): the data the coil carries.

A cell ``k`` adds the MMF ``R_e[k] (phi - phi_k)`` to the magnetic circuit, with
``tau_k d(phi_k)/dt = phi - phi_k`` and ``tau_k = G_e[k] / R_e[k]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["EddyCells", "NO_EDDY"]


@dataclass(frozen=True)
class EddyCells:
    """Foster eddy cells: reluctances ``R_e`` (A/Wb) and conductances ``G_e`` (S)."""

    R_e: np.ndarray
    G_e: np.ndarray

    @property
    def tau(self) -> np.ndarray:
        """Cell time constants ``G_e / R_e``, s."""
        return self.G_e / self.R_e


NO_EDDY = EddyCells(np.zeros(0), np.zeros(0))
