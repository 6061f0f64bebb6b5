"""Capacitor and supplementary-inductor activation in the moving-armature step.

The circuits are those of :class:`fem.activation.Circuit` (the lumped model's keys). In
the moving step (:func:`fem.dynamics.run_moving`) the coil sees a Thevenin pair
``(V_t, R_t)`` per step; the circuit's own state is folded into it by the step's scheme
``du/dt ~ alpha u_{n+1} - hist`` (``hist = w1 u_n + w2 u_{n-1}``):

* capacitor, ``C dv_C/dt = i``, ``V_up - v_C`` through ``R_on``:
  ``v_C' = (hist_v + i'/C) / alpha``, so ``V_t = V_up - hist_v / alpha`` and
  ``R_t = R_on + 1 / (alpha C)``;
* inductor, ``L_s`` in series with ``R_on + R_s`` from ``V_sup``:
  ``L_s di/dt = L_s (alpha i' - hist_i)``, so ``V_t = V_sup + L_s hist_i`` and
  ``R_t = R_on + R_s + alpha L_s``.

This is the monolithic implicit scheme of :func:`fem.activation.run_activation` on
``(A, i, v_C)`` with the circuit unknowns eliminated, exactly, so the band solver keeps
its one sparse LU per scheme coefficient and source resistance. ``V_sens = V_t - R_t i``
is the coil's terminal voltage. The inductor junction (:func:`fem.activation.junction`,
flux or energy rule) is taken on the stiffness at the present gap. Activation starts at
the first grid time at or after ``t_activate`` with an implicit-Euler step, as in
:func:`fem.activation.run_activation`; no restoration.
"""

from __future__ import annotations

import math

import numpy as np

from .activation import Circuit, junction

__all__ = ["ActivationDrive"]


class ActivationDrive:
    """Stand-by, then the capacitor or inductor activation of ``circuit``.

    Parameters
    ----------
    circuit : Circuit
        ``activation`` ``"capacitor"`` or ``"inductor"``, ``t_activate >= 0``.
    h : float
        Time step, s.
    """

    def __init__(self, circuit: Circuit, h: float):
        if circuit.activation not in ("capacitor", "inductor") or circuit.t_activate < 0:
            raise ValueError("ActivationDrive: a capacitor or inductor activation with t_activate >= 0")
        self.c, self.h = circuit, h
        self.active = False
        self.n_act = math.ceil(circuit.t_activate / h - 1e-12)  # as run_activation
        self.t_act = math.nan
        self.spark = 0.0  # J, lost at the inductor junction
        self.v_C = self.v_C_prev = circuit.V_C0  # V (frozen until the capacitor is in the loop)

    def due(self, n: int) -> bool:
        """True when the activation starts at the grid time ``n h`` (the first at or after
        ``t_activate``).

        Parameters
        ----------
        n : int
            Step index.
        """
        return not self.active and n == self.n_act

    def activate(self, t: float, P, A: np.ndarray, K) -> tuple[np.ndarray, float] | None:
        """Enter the activation at ``t`` (s): the capacitor at ``V_C0``, or the inductor's
        junction on the field ``A`` (Wb/m) with the stiffness ``K`` of the present gap.

        Returns ``(A_new, i_a)`` after an inductor junction, else None.

        Parameters
        ----------
        t : float
            Time, s.
        P : Problem
            Linear materials.
        A : ndarray
            Whole nodal field before the activation, Wb/m.
        K : sparse matrix
            Stiffness at the present gap.
        """
        c = self.c
        self.active, self.t_act = True, t
        self.v_C = self.v_C_prev = c.V_C0
        if c.activation == "inductor":
            A_new, i_a, self.spark = junction(P, A, c.L_s, c.i_2, c.junction, K=K)
            return A_new, i_a
        return None

    def thevenin(self, coeffs: tuple, i_n: float, i_prev: float) -> tuple[float, float]:
        """``(V_t, R_t)`` (V, ohm) the coil sees over the step.

        Parameters
        ----------
        coeffs : tuple
            ``(alpha, w1, w2)`` of the step's scheme (1/s).
        i_n, i_prev : float
            Coil current at the last two grid times, A.
        """
        V_x, R_x, L_x, a_C, _ = self.c.mode(self.active)
        alpha, w1, w2 = coeffs
        hist_v = w1 * self.v_C + w2 * self.v_C_prev
        hist_i = w1 * i_n + w2 * i_prev
        return V_x - a_C * hist_v / alpha + L_x * hist_i, R_x + a_C / (alpha * self.c.C) + alpha * L_x

    def advance(self, coeffs: tuple, i_new: float) -> None:
        """Update the capacitor voltage with the step's current ``i_new`` (A).

        Parameters
        ----------
        coeffs : tuple
            ``(alpha, w1, w2)`` of the step's scheme (1/s).
        i_new : float
            Coil current at the end of the step, A.
        """
        if self.active and self.c.activation == "capacitor":
            alpha, w1, w2 = coeffs
            v = (w1 * self.v_C + w2 * self.v_C_prev + i_new / self.c.C) / alpha
            self.v_C_prev, self.v_C = self.v_C, v

    def columns(self, i: float) -> dict:
        """``P_supp``, ``P_supply``, ``P_ext`` (W) and ``v_C`` (V) at the coil current
        ``i`` (A): the source's power ``V_source i`` and the loss in the external
        resistors (``R_on``, ``R_s``; ``Z_x`` in stand-by).

        Parameters
        ----------
        i : float
            Coil current, A.
        """
        _, R_x, _, _, V_src = self.c.mode(self.active)
        return {"P_supp": 0.0, "P_supply": V_src * i, "P_ext": R_x * i * i, "v_C": self.v_C}
