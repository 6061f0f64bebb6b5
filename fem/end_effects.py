"""The 2.5-D corrections of the planar model: end-effect factor and end-turn inductance.

The planar model lets the eddy currents (along z) close at infinity and counts only the
straight coil sides. Two corrections for the finite depth ``D`` (m):

* :func:`plate_end_factor`: a conducting plate of width ``W`` (the eddy loop's width in
  the x-z plane) and depth ``D``, resistance-limited with a uniform normal ``dB/dt``,
  has the stream function ``psi`` of its currents solving ``lap psi = -sigma dB/dt``,
  ``psi = 0`` on the edges; its loss is ``int psi`` - the Prandtl torsion problem of a
  rectangular bar. Against the strip (``D -> inf``, the planar model) the loss, hence
  the effective conductivity of the planar model, is multiplied by the torsion
  constant ratio (S. Timoshenko, J. N. Goodier, *Theory of Elasticity*, 2nd ed.,
  McGraw-Hill 1951, section 109, eq. for the torsion of a rectangular bar)::

      k = 1 - (192 / pi^5) (W / D) sum_{n odd} tanh(n pi D / (2 W)) / n^5,   W <= D

  (``W > D``: the roles of the sides swap and ``k`` is the ratio to the planar model's
  loss ``W^3 D / 12`` per unit ``sigma (dB/dt)^2``). Lock defaults (W = 60 mm, the
  E-core's full width; D = 200 mm): k = 0.811.
* :func:`end_turn_inductance`: the coil's end turns (outside the model depth) as the
  difference between the air inductance of the whole rectangular turn (sides
  ``a = 2 x_c`` across the centre leg, ``b = D``) and that of its two straight sides,
  which the planar model already holds; filamentary formula of F. W. Grover,
  *Inductance Calculations*, Van Nostrand 1946 (rectangle of round wire) with the
  bundle's geometric mean distance ``0.2235 (w + h)`` of its ``w x h`` cross-section
  (Grover, Table of g.m.d.; also Rosa & Grover, Bull. Bur. Standards 8, 1912)::

      L_rect = mu0/pi [a ln(2a/g) + b ln(2b/g) + 2 sqrt(a^2 + b^2)
                       - a asinh(a/b) - b asinh(b/a) - 2 (a + b)]
      L_sides = mu0/pi b ln(a/g),     L_end = N^2 (L_rect - L_sides)

  Lock defaults (a = 30 mm, b = 200 mm, g = 7.6 mm, N = 870): L_end = 0.26 mH, 1.3e-5 of
  the stand-by 20.7 H: negligible for this lock (air paths beside an iron circuit).
"""

from __future__ import annotations

import math

import numpy as np

from .materials import MU0

__all__ = ["plate_end_factor", "end_turn_inductance", "rectangle_inductance"]


def plate_end_factor(width: float, depth: float, terms: int = 200) -> float:
    """Loss of a ``width x depth`` plate over the planar model's (-), in (0, 1].

    Parameters
    ----------
    width : float
        Width of the eddy-current loop in the planar cross-section (m).
    depth : float
        Out-of-plane length (m).
    terms : int
        Odd terms of the series.

    Examples
    --------
    >>> round(plate_end_factor(0.06, 0.2), 3)
    0.811
    >>> round(plate_end_factor(0.06, 1e3), 4)      # a long plate: the planar model
    1.0
    """
    if not (width > 0 and depth > 0):
        raise ValueError("width and depth must be > 0")
    a, b = min(width, depth), max(width, depth)
    n = 2 * np.arange(terms) + 1
    ratio = 1 - 192 / math.pi**5 * (a / b) * float(np.sum(np.tanh(n * math.pi * b / (2 * a)) / n**5))
    J = a**3 * b * ratio / 3  # torsion constant (units of a^3 b)
    return J / (width**3 * depth / 3)  # over the strip of width ``width``


def rectangle_inductance(a: float, b: float, g: float) -> float:
    """Self-inductance (H) of a rectangular filament loop ``a x b`` (m) of g.m.d. ``g``.

    Parameters
    ----------
    a, b : float
        Side lengths of the loop, m.
    g : float
        Geometric mean distance of the conductor's cross-section, m.
    """
    d = math.hypot(a, b)
    return (
        MU0
        / math.pi
        * (
            a * math.log(2 * a / g)
            + b * math.log(2 * b / g)
            + 2 * d
            - a * math.asinh(a / b)
            - b * math.asinh(b / a)
            - 2 * (a + b)
        )
    )


def end_turn_inductance(geom, N: float) -> float:
    """End-turn inductance (H) of the coil of ``geom`` with ``N`` turns (see above).

    Parameters
    ----------
    geom : fem.geometry.EcoreGeometry
    N : float
        Turns.

    Examples
    --------
    >>> from fem.geometry import EcoreGeometry
    >>> round(end_turn_inductance(EcoreGeometry(), 870) * 1e3, 2)
    0.26
    """
    c = geom.coil
    w, h = c.x1 - c.x0, c.y1 - c.y0
    g = 0.2235 * (w + h)
    a, b = c.x0 + c.x1, geom.depth  # 2 x centre of the coil side
    return N**2 * (rectangle_inductance(a, b, g) - MU0 / math.pi * b * math.log(a / g))
