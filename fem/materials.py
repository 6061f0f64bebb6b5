"""Materials: linear (mu_r, sigma) and nonlinear B-H curves; lamination as conductivity.

A material gives the reluctivity ``nu(b2)`` (m/H) as a function of ``b2 = |B|^2``
(T^2), its derivative ``dnu/db2`` (for Newton), the magnetic energy density
``w(B) = int_0^B H dB'`` (J/m^3) and an electrical conductivity ``sigma`` (S/m).

Lamination (the eddy currents flow along z, across the sheets of a laminated part) is
an effective conductivity, as the thesis's COMSOL model did (section 5.3):
``"laminated"`` -> 0 (negligible), ``"partial"`` -> ``partial_factor * sigma``,
``"solid"`` -> ``sigma``. The same rule applies to the armature and to the E-core
(:class:`fem.build.MaterialSpec`): Chapter 5 of the thesis varies the lamination of the
whole conductor, Chapter 6 pairs a laminated core with a solid armature.

B-H curves (published data, cited):

* ``"1010"``: AISI 1010 low-carbon steel, the "1010 Steel" curve of the FEMM 4.2
  materials library (D. Meeker, *Finite Element Method Magnetics*, femm.info), used
  for the armature. Conductivity 7.0 MS/m (FEMM library value for 1010 is not given;
  7.0e6 S/m is the handbook value for annealed 1010, ASM Handbook vol. 1).
* ``"M940-100A"``: non-oriented electrical sheet M940-100A (EN 10106), the
  mu_r(B) approximation of T. Roschke, *Entwurf geregelter elektromagnetischer
  Antriebe fuer Luftschuetze*, VDI 2000, as tabulated in the Modelica Standard
  Library (Modelica.Magnetic.FluxTubes.Material.SoftMagnetic.ElectricSheet.M940_100A:
  mu_i = 680, B_myMax = 1.26 T, c_a = 17760, c_b = 3.13, n = 13.9), for the core.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .errors import MaterialError

__all__ = [
    "MU0",
    "LinearMaterial",
    "BHMaterial",
    "AIR",
    "COPPER",
    "bh_material",
    "lamination_conductivity",
    "LAMINATIONS",
    "STEEL_1010_BH",
    "roschke_bh",
]

MU0 = 4e-7 * math.pi
LAMINATIONS = ("laminated", "partial", "solid")


@dataclass(frozen=True)
class LinearMaterial:
    """Constant permeability and conductivity.

    Parameters
    ----------
    name : str
    mu_r : float
        Relative permeability (-), > 0.
    sigma : float
        Conductivity (S/m), >= 0.
    """

    name: str
    mu_r: float = 1.0
    sigma: float = 0.0

    def __post_init__(self):
        if not (self.mu_r > 0 and math.isfinite(self.mu_r)):
            raise MaterialError(f"material {self.name}: mu_r = {self.mu_r!r} must be > 0")
        if not (self.sigma >= 0 and math.isfinite(self.sigma)):
            raise MaterialError(f"material {self.name}: sigma = {self.sigma!r} must be >= 0")

    linear = True

    def nu(self, b2):
        """Reluctivity ``1/(mu0 mu_r)`` (m/H) at ``|B|^2 = b2``.

        Parameters
        ----------
        b2 : array_like
            ``|B|^2``, T^2.
        """
        return np.full_like(np.asarray(b2, float), 1.0 / (MU0 * self.mu_r))

    def dnu_db2(self, b2):
        """d nu / d(b2): zero for a linear material (m/(H T^2)).

        Parameters
        ----------
        b2 : array_like
            ``|B|^2``, T^2.
        """
        return np.zeros_like(np.asarray(b2, float))

    def energy_density(self, b2):
        """``B^2 / (2 mu0 mu_r)`` (J/m^3).

        Parameters
        ----------
        b2 : array_like
            ``|B|^2``, T^2.
        """
        return 0.5 * np.asarray(b2, float) / (MU0 * self.mu_r)

    def with_sigma(self, sigma: float) -> LinearMaterial:
        """The same material with another conductivity.

        Parameters
        ----------
        sigma : float
            Conductivity, S/m.
        """
        return LinearMaterial(self.name, self.mu_r, sigma)


@dataclass(frozen=True)
class BHMaterial:
    """A single-valued B-H curve (no hysteresis), monotone cubic in B.

    Beyond the last point the curve continues with slope mu0 (saturated).

    Parameters
    ----------
    name : str
    B, H : array_like
        Curve points (T, A/m), strictly increasing, starting at (0, 0).
    sigma : float
        Conductivity (S/m).
    """

    name: str
    B: tuple
    H: tuple
    sigma: float = 0.0
    _spl: Any = field(default=None, repr=False, compare=False)  # set in __post_init__

    linear = False

    def __post_init__(self):
        from scipy.interpolate import PchipInterpolator

        B, H = np.asarray(self.B, float), np.asarray(self.H, float)
        if B.shape != H.shape or B.size < 3 or B[0] != 0 or H[0] != 0:
            raise MaterialError(f"B-H curve {self.name}: need >= 3 points starting at (0, 0)")
        if np.any(np.diff(B) <= 0) or np.any(np.diff(H) <= 0):
            raise MaterialError(f"B-H curve {self.name}: B and H must increase strictly")
        if not self.sigma >= 0:
            raise MaterialError(f"material {self.name}: sigma = {self.sigma!r} must be >= 0")
        spl = PchipInterpolator(B, H, extrapolate=False)
        object.__setattr__(self, "_spl", (spl, spl.derivative(), spl.antiderivative(), B[-1], H[-1]))

    @property
    def mu_r_initial(self) -> float:
        """Relative permeability at B -> 0 (-)."""
        return float(self.B[1] / self.H[1] / MU0)

    def _H(self, b):
        spl, dspl, _, bmax, hmax = self._spl
        b = np.abs(b)
        inside = b <= bmax
        h = np.where(inside, spl(np.minimum(b, bmax)), hmax + (b - bmax) / MU0)
        dh = np.where(inside, dspl(np.minimum(b, bmax)), 1 / MU0)
        return h, dh

    def nu(self, b2):
        """Reluctivity H/B (m/H) at ``|B|^2 = b2``.

        Parameters
        ----------
        b2 : array_like
            ``|B|^2``, T^2.
        """
        spl, dspl, _, bmax, hmax = self._spl
        b = np.sqrt(np.maximum(np.asarray(b2, float), 0.0))
        inside = b <= bmax
        h = np.where(inside, spl(np.minimum(b, bmax)), hmax + (b - bmax) / MU0)
        small = b < 1e-6
        out = np.asarray(h / np.where(small, 1.0, b))
        if np.any(small):  # dH/dB there (only where needed: a spline evaluation costs)
            out[small] = dspl(b[small])
        return out

    def dnu_db2(self, b2):
        """d nu / d(b2) = (dH/dB - nu) / (2 b2) (m/(H T^2)).

        Parameters
        ----------
        b2 : array_like
            ``|B|^2``, T^2.
        """
        b2 = np.maximum(np.asarray(b2, float), 0.0)
        b = np.sqrt(b2)
        h, dh = self._H(b)
        small = b < 1e-3
        bs = np.where(small, 1.0, b)
        return np.where(small, 0.0, (dh - h / bs) / (2 * bs**2))

    def energy_density(self, b2):
        """int_0^B H dB' (J/m^3).

        Parameters
        ----------
        b2 : array_like
            ``|B|^2``, T^2.
        """
        _, _, ispl, bmax, hmax = self._spl
        b = np.sqrt(np.maximum(np.asarray(b2, float), 0.0))
        inside = b <= bmax
        w = ispl(np.minimum(b, bmax))
        extra = hmax * (b - bmax) + 0.5 * (b - bmax) ** 2 / MU0
        return np.where(inside, w, ispl(bmax) + extra)

    def with_sigma(self, sigma: float) -> BHMaterial:
        """The same curve with another conductivity.

        Parameters
        ----------
        sigma : float
            Conductivity, S/m.
        """
        return BHMaterial(self.name, self.B, self.H, sigma)


#: FEMM 4.2 library "1010 Steel": (H in A/m, B in T), up to 1.73 T at 7958 A/m; the
#: library's higher points continue it to 2.2 T at 1.59e5 A/m.
STEEL_1010_BH = (
    (
        0.0,
        238.7,
        318.3,
        358.1,
        437.7,
        477.5,
        636.6,
        795.8,
        1114.1,
        1273.2,
        1591.5,
        2228.2,
        3183.1,
        4774.6,
        6366.2,
        7957.7,
        15915.5,
        47746.5,
        63662.0,
        79577.5,
        159155.0,
    ),
    (
        0.0,
        0.2003,
        0.3204,
        0.40045,
        0.50055,
        0.5606,
        0.7908,
        0.9310,
        1.1014,
        1.2016,
        1.302,
        1.4028,
        1.524,
        1.626,
        1.698,
        1.73,
        1.87,
        2.04,
        2.07,
        2.095,
        2.2,
    ),
)


def roschke_bh(mu_i, B_mymax, c_a, c_b, n, b_max=2.0, npts=60):
    """Points (B, H) of Roschke's approximation ``mu_r(B_N) = 1 + (mu_i - 1 + c_a B_N) /
    (1 + c_b B_N + B_N^n)``, ``B_N = B / B_mymax``, ``H = B / (mu0 mu_r)``.

    Parameters
    ----------
    mu_i, B_mymax, c_a, c_b, n : float
        Roschke's parameters (-, T, -, -, -).
    b_max : float
        Largest B of the table (T).
    npts : int
        Number of points.
    """
    B = np.linspace(0.0, b_max, npts)
    bn = B / B_mymax
    mu_r = 1 + (mu_i - 1 + c_a * bn) / (1 + c_b * bn + bn**n)
    H = np.where(B > 0, B / (MU0 * mu_r), 0.0)
    return tuple(B), tuple(H)


AIR = LinearMaterial("air", 1.0, 0.0)
COPPER = LinearMaterial("copper (stranded coil)", 1.0, 0.0)  # stranded: no eddy currents


def bh_material(name: str, sigma: float | None = None) -> BHMaterial:
    """A library B-H material by name.

    Parameters
    ----------
    name : {"1010", "M940-100A"}
    sigma : float, optional
        Conductivity (S/m); default: the library value (7.0e6 for 1010, 0 for the sheet).
    """
    if name == "1010":
        H, B = STEEL_1010_BH
        return BHMaterial("1010 steel (FEMM)", tuple(B), tuple(H), 7.0e6 if sigma is None else sigma)
    if name == "M940-100A":
        B, H = roschke_bh(680.0, 1.26, 17760.0, 3.13, 13.9)
        return BHMaterial("M940-100A (Roschke)", B, H, 0.0 if sigma is None else sigma)
    raise MaterialError(f"unknown B-H material {name!r}: expected '1010' or 'M940-100A'", "bh", name)


def lamination_conductivity(
    sigma: float, kind: str, partial_factor: float = 0.1, part: str = "armature"
) -> float:
    """Effective conductivity (S/m) along z of a part with lamination ``kind``.

    Parameters
    ----------
    sigma : float
        Conductivity of the solid material (S/m).
    kind : {"laminated", "partial", "solid"}
    partial_factor : float
        Factor of a partially laminated part, in (0, 1).
    part : str
        Name of the part (the key named by a refusal: ``"armature"`` or ``"core"``).

    Examples
    --------
    >>> lamination_conductivity(7e6, "partial", 0.1)
    700000.0
    """
    if kind == "laminated":
        return 0.0
    if kind == "partial":
        if not 0 < partial_factor < 1:
            raise MaterialError(
                f"partial_factor = {partial_factor!r}: must be in (0, 1)", "partial_factor", partial_factor
            )
        return sigma * partial_factor
    if kind == "solid":
        return sigma
    raise MaterialError(f"{part} lamination {kind!r}: expected one of {', '.join(LAMINATIONS)}", part, kind)
