"""Kinematic replay with a capacitor or supplementary-inductor activation.

:func:`cosim.lumped.replay.replay` drives the coil by a Thevenin pair; the capacitor and
inductor circuits (the reference's ``circuit.activation``) carry a state of their own.
Here, along the imposed opening ``x(t)`` (linear between samples): stand-by ``V_sup``
through ``Z_x`` up to ``t_act``, then

* capacitor: ``N dphi/dt = V_up - v_C - (R_on + R_c) i``, ``C dv_C/dt = i``, ``v_C(t_act)
  = V_C0``;
* inductor: ``N dphi/dt + L_s di/dt = V_sup - (R_on + R_s + R_c) i`` after the junction
  (:func:`cosim.lumped.reference.junction_current`, flux or energy rule), ``di/dt``
  through the coil law's gradient and the imposed ``dx/dt`` (as the reference's
  ``derivatives``).

No restoration (the FEM keeps the activation to the end). The sample at ``t_act`` is the
state before the activation, as the FEM records it.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from .coil import CoilParams
from .constants import MU0
from .reference import junction_current

__all__ = ["replay_activation"]


def _flux_rate(coil: CoilParams, phi, phik, dphik, x, dx, V, R, L, i) -> float:
    """``dphi/dt`` (Wb/s) of ``N dphi + L di = (V - (R + R_c) i) dt`` (the reference's)."""
    if L == 0.0:
        return (V - (R + coil.R_c) * i) / coil.N
    Re = coil.eddy.R_e
    if coil.armature:
        d_phi, d_phik, d_x = coil.current_gradient(phi, phik, x)
        return (V - (R + coil.R_c) * i - L * (d_x * dx + float(d_phik @ dphik))) / (coil.N + L * d_phi)
    if coil.law is None:
        g_phi, g_x = coil.reluctance(x), phi / (MU0 * coil.A_eq)
    else:
        g_phi, g_x = coil.mmf_gradient(phi, x)
    a = (g_phi + Re.sum()) / coil.N
    b = (g_x * dx - float(np.sum(Re * dphik))) / coil.N
    return (V - (R + coil.R_c) * i - L * b) / (coil.N + L * a)


def _rate(t, x, v):
    """``dx/dt`` (m/s) as a function of time: ``v`` interpolated, or the slope of ``x``."""
    if v is not None:
        v = np.asarray(v, float)
        return lambda tt: float(np.interp(tt, t, v))
    slopes = np.diff(x) / np.diff(t)

    def slope(tt):
        k = min(max(int(np.searchsorted(t, tt, side="right")) - 1, 0), t.size - 2)
        return float(slopes[k])

    return slope


def replay_activation(
    coil: CoilParams, t, x, circuit: dict, t_act: float, v=None, rtol: float = 1e-9
) -> dict:
    """Integrate the coil along ``x(t)`` through stand-by and the activation at ``t_act``.

    Parameters
    ----------
    coil : CoilParams
    t, x : array_like
        Times (s, increasing) and openings (m) of the replayed motion.
    circuit : dict
        Scenario ``[circuit]`` keys (SI): ``V_sup``, ``Z_x``, ``activation``
        (``"capacitor"`` or ``"inductor"``), ``V_up``, ``R_on``, ``C``, ``V_C0``,
        ``L_s``, ``i_2``, ``R_s``, ``junction``.
    t_act : float
        Activation time, s (a sample time: the FEM's first grid time at or after
        ``solver.t_activate``).
    v : array_like, optional
        Velocities ``dx/dt`` (m/s) at ``t`` (linear between samples; the FEM's ``v``
        column), for the inductor's ``di/dt``; default the slopes of ``x`` between
        samples (a drive jumping at every sample: slower to integrate).
    rtol : float
        Relative tolerance of the stiff integrator.

    Returns
    -------
    dict
        ``i`` (A), ``V_sens`` (V), ``psi`` (Wb), ``x_eddy`` (m), ``f_m`` (N), ``v_C`` (V)
        at ``t``.
    """
    t, x = np.asarray(t, float), np.asarray(x, float)
    c, ne = circuit, coil.n_eddy
    rate = _rate(t, x, v)
    Re, Ge = coil.eddy.R_e, coil.eddy.G_e
    cap = c["activation"] == "capacitor"
    modes = {  # (V, R, L) of stand-by and activation
        False: (c["V_sup"], c["Z_x"], 0.0),
        True: (c["V_up"], c["R_on"], 0.0) if cap else (c["V_sup"], c["R_on"] + c["R_s"], c["L_s"]),
    }

    def rhs(tt, y, active):
        phi, phik, vC = y[0], y[1 : 1 + ne], y[-1]
        xx = float(np.interp(tt, t, x))
        if coil.armature:
            st = coil.state(phi, phik, xx)
            i, drive = st.i, st.phi_a
        else:
            i, drive = coil.current(phi, phik, xx), phi
        V, R, L = modes[active]
        V = V - vC if (active and cap) else V
        out = np.empty_like(y)
        out[1 : 1 + ne] = Re * (drive - phik) / Ge if ne else 0.0
        out[0] = _flux_rate(coil, phi, phik, out[1 : 1 + ne], xx, rate(tt), V, R, L, i)
        out[-1] = i / c["C"] if (active and cap) else 0.0
        return out

    i_sb = c["V_sup"] / (c["Z_x"] + coil.R_c)
    y0 = np.r_[np.full(1 + ne, coil.flux_for_current(i_sb, float(x[0]))), c["V_C0"]]
    y0[1 : 1 + ne] = coil.relaxed_cells(y0[0], float(x[0]))
    scale = abs(y0[0]) or coil.flux_for_current(1.0, float(x[0]))
    Y = np.empty((y0.size, t.size))
    segs = ((t[0], t_act, t <= t_act + 1e-12, False), (t_act, t[-1], t > t_act + 1e-12, True))
    for a, b, sel, active in segs:
        if active:  # enter the activation at t_act
            y0 = y0.copy()
            y0[-1] = c["V_C0"]
            if not cap:
                xa = float(np.interp(a, t, x))
                jc = junction_current(coil, y0[0], y0[1 : 1 + ne], xa, c["L_s"], c["i_2"], c["junction"])
                y0[0] = jc[0]
        if b <= a or not sel.any():
            continue
        sol = solve_ivp(
            rhs,
            (a, b),
            y0,
            method="Radau",
            t_eval=t[sel],
            rtol=rtol,
            atol=np.r_[np.full(1 + ne, scale * rtol * 1e-2), 1e-6],
            max_step=float(np.min(np.diff(t))),
            dense_output=True,
            args=(active,),
        )
        if sol.status != 0:
            raise RuntimeError(f"replay failed: {sol.message}")
        Y[:, sel] = sol.y
        y0 = sol.sol(b)
    return _outputs(coil, t, x, Y, rhs, modes, cap, t_act)


def _outputs(coil: CoilParams, t, x, Y, rhs, modes, cap, t_act) -> dict:
    """The replay's columns from its states ``Y`` at ``t``."""
    ne, N = coil.n_eddy, coil.N
    out = {k: np.empty(t.size) for k in ("i", "V_sens", "psi", "x_eddy", "f_m", "v_C")}
    for j in range(t.size):
        phi, phik, vC = Y[0, j], Y[1 : 1 + ne, j], Y[-1, j]
        active = bool(t[j] > t_act + 1e-12)
        i = coil.current(phi, phik, x[j])
        V, R, L = modes[active]
        if L == 0.0:
            V_sens = V - (vC if (active and cap) else 0.0) - R * i
        else:  # the coil's terminal voltage R_c i + N dphi/dt
            V_sens = coil.R_c * i + N * rhs(t[j], Y[:, j], active)[0]
        out["i"][j], out["V_sens"][j], out["psi"][j] = i, V_sens, N * phi
        out["x_eddy"][j], out["f_m"][j], out["v_C"][j] = (
            coil.x_eddy(phi, phik, 0.0, x[j]),
            coil.force(phi, x[j], phik),
            vC,
        )
    return out
