"""Kinematic replay: the lumped coil's electromagnetics with the armature's x(t) imposed.

Validation mode of ``selfsense validate``: the FEM's opening ``x(t)`` drives the lumped coil, so the
comparison isolates the coil law and the eddy cells from the mechanics. States: main
flux ``phi`` and eddy fluxes ``phi_k``; drive a Thevenin source ``(V_th(t), R_th(t))``:

    N dphi/dt = V_th - (R_th + R_c) i,   dphi_k/dt = R_e[k] (phi - phi_k) / G_e[k]

with ``i`` from :meth:`cosim.lumped.coil.CoilParams.current` (analytic or table law; an
eddy-displacement curve, ``coil.curve``, on the same time axis as ``t``; with
``coil.cell_flux = "armature"`` the cells follow the armature's flux ``phi_a`` instead of
``phi``).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from .coil import CoilParams

__all__ = ["replay"]


def _const(v):
    return v if callable(v) else (lambda t: v)


def replay(coil: CoilParams, t, x, V_th, R_th, rtol: float = 1e-9, breaks=()) -> dict:
    """Integrate the coil along the imposed opening ``x(t)`` (linear between samples).

    Parameters
    ----------
    coil : CoilParams
    t, x : array_like
        Times (s, increasing, from the start) and openings (m) of the replayed motion.
    V_th, R_th : float or callable
        Thevenin drive (V, ohm), constant or functions of time (s); the coil starts in
        its stand-by steady state at ``x[0]`` under ``V_th(t[0]), R_th(t[0])``.
    rtol : float
        Relative tolerance of the stiff integrator.
    breaks : sequence of float
        Times (s) where the drive jumps (e.g. the switch to activation); the integrator
        restarts there.

    Returns
    -------
    dict
        ``i`` (A), ``V_sens`` (V), ``psi`` (Wb), ``x_eddy`` (m), ``f_m`` (N) at ``t``.
    """
    t, x = np.asarray(t, float), np.asarray(x, float)
    ne, N = coil.n_eddy, coil.N
    Re, Ge = coil.eddy.R_e, coil.eddy.G_e
    Vf, Rf = _const(V_th), _const(R_th)

    def xt(tt):
        return float(np.interp(tt, t, x))

    def rhs(tt, y):
        phi, phik = y[0], y[1:]
        if coil.armature:
            st = coil.state(phi, phik, xt(tt))
            i, drive = st.i, st.phi_a
        else:
            i, drive = coil.current(phi, phik, xt(tt), tt), phi
        out = np.empty_like(y)
        out[0] = (Vf(tt) - (Rf(tt) + coil.R_c) * i) / N
        out[1:] = Re * (drive - phik) / Ge if ne else 0.0
        return out

    i_sb = Vf(t[0]) / (Rf(t[0]) + coil.R_c)
    y0 = np.full(1 + ne, coil.flux_for_current(i_sb, float(x[0]), float(t[0])))
    y0[1:] = coil.relaxed_cells(y0[0], float(x[0]))
    scale = abs(y0[0]) or coil.flux_for_current(1.0, float(x[0]))
    edges = [t[0], *sorted(b for b in breaks if t[0] < b < t[-1]), t[-1]]
    Y = np.empty((1 + ne, t.size))
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (t >= a) & ((t < b) if b < t[-1] else (t <= b))
        sol = solve_ivp(
            rhs,
            (a, b),
            y0,
            method="Radau",
            t_eval=t[sel],
            rtol=rtol,
            atol=scale * rtol * 1e-2,
            max_step=float(np.min(np.diff(t))),
            dense_output=True,
        )
        if sol.status != 0:
            raise RuntimeError(f"replay failed: {sol.message}")
        Y[:, sel] = sol.y
        y0 = sol.sol(b)
    out = {k: np.empty(t.size) for k in ("i", "V_sens", "psi", "x_eddy", "f_m")}
    for j in range(t.size):
        phi, phik = Y[0, j], Y[1:, j]
        i = coil.current(phi, phik, x[j], t[j])
        out["i"][j] = i
        # a sample at a jump takes the drive before it, like the FEM's t > t_act + 1e-12
        out["V_sens"][j] = Vf(t[j]) - Rf(t[j]) * i
        out["psi"][j] = N * phi
        out["x_eddy"][j] = coil.x_eddy(phi, phik, t[j], x[j])
        out["f_m"][j] = coil.force(phi, x[j], phik)
    return out
