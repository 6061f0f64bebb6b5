"""Physical constants of the lumped lock model (SI units)."""

from __future__ import annotations

import math

__all__ = ["MU0", "G"]

MU0 = 4e-7 * math.pi  # permeability of free space, H/m (the thesis's value)
G = 9.80665  # standard gravity, m/s^2
