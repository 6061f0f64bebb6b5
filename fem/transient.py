"""Transient magnetodiffusion coupled to the voltage-driven coil, armature fixed.

Unknowns ``u = (A_free, i)``, solved monolithically::

    M dA/dt + K(A) A - c i          = 0                 (field, per unit depth)
    k c^T dA/dt + (R_c + R_th) i    = V_th(t)           (coil: V_sens = R_c i + dpsi/dt)

with ``psi = k c^T A`` and the Thevenin drive ``V_sens = V_th - R_th i`` (stand-by:
``V_th = V_sup``, ``R_th = Z_x``).

Energy bookkeeping per step (``Adot`` the scheme's discrete derivative): the terminal
power ``V_sens i = R_c i^2 + i dpsi/dt`` and ``i k c^T Adot = P_eddy + k Adot^T K A``; the
last term integrates to the change of magnetic energy up to the scheme's numerical
dissipation (O(h) for Euler, smaller for BDF2), which is reported as ``E_numerical``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .assembly import Problem
from .statics import eggshell_matrix, solve_static
from .timestep import Stepper

__all__ = ["TransientResult", "initial_unknowns", "run_transient"]


@dataclass
class TransientResult:
    """Time series of a transient (full-model quantities, SI units).

    ``columns`` has ``i, V_sens, psi, phi, f_m, P_eddy, W_mag, P_ohm`` (A, V, Wb, Wb, N,
    W, J, W); ``snapshots`` maps step index -> (t, A, dA/dt) for the field output.

    Attributes
    ----------
    time : ndarray
        Record times, s.
    columns : dict
        ``{name: ndarray}`` of the recorded quantities (units above).
    snapshots : dict
        ``{step: (t, A, dA/dt)}`` of the kept fields.
    factorizations : int
        Sparse factorisations of the run.
    newton_iterations : int
        Newton iterations of the run (B-H materials).
    interrupted : bool
        True when the run stopped early (Ctrl-C) and the records end there.
    """

    time: np.ndarray
    columns: dict
    snapshots: dict = field(default_factory=dict)
    factorizations: int = 0
    newton_iterations: int = 0
    interrupted: bool = False

    def truncated(self, n_done: int) -> TransientResult:
        """The first ``n_done + 1`` records (after an interruption), flagged.

        Parameters
        ----------
        n_done : int
            The last completed step.
        """
        k = n_done + 1
        snaps = {j: v for j, v in self.snapshots.items() if j <= n_done}
        return TransientResult(
            self.time[:k].copy(),
            {a: b[:k].copy() for a, b in self.columns.items()},
            snaps,
            self.factorizations,
            self.newton_iterations,
            True,
        )

    def energy_balance(self) -> dict:
        """Integrated energies (J): input at the coil terminals, ohmic, eddy, change of
        magnetic energy, work of the magnetic force on a moving armature (``E_mech``), and
        the relative mismatch ``(in - out) / max(|in|, |E_mech|)``."""
        c, t = self.columns, self.time
        h = np.diff(t)
        # right-point rule: the implicit schemes satisfy their identities at t_{n+1}
        E_in = float(np.sum(h * (c["V_sens"] * c["i"])[1:]))
        E_ohm = float(np.sum(h * c["P_ohm"][1:]))
        E_mech = float(np.sum(h * c["P_mech"][1:])) if "P_mech" in c else 0.0
        E_eddy = float(np.sum(h * c["P_eddy"][1:]))
        dW = float(c["W_mag"][-1] - c["W_mag"][0])
        ref = max(abs(E_in), abs(E_mech))
        return {
            "E_in": E_in,
            "E_ohm": E_ohm,
            "E_eddy": E_eddy,
            "dW_mag": dW,
            "E_mech": E_mech,
            "rel_mismatch": (E_in - E_ohm - E_eddy - dW - E_mech) / ref if ref else 0.0,
        }


def initial_unknowns(P: Problem, initial: str, V_th, Rth, R_c: float, i0: float | None = None) -> np.ndarray:
    """Field-circuit unknowns ``(A_free, i)`` at ``t = 0``: zero, or the stand-by state
    (the static field of ``i0``, by default the DC current ``V_th(0)/(R_c + R_th(0))``).

    Parameters
    ----------
    P : Problem
        The assembled half model.
    initial : {"zero", "standby"}
        Switch-on from zero current, or start from the steady stand-by state.
    V_th, Rth : callable
        Thevenin source voltage (V) and resistance (ohm) as functions of time (s).
    R_c : float
        Coil resistance, ohm.
    i0 : float, optional
        Stand-by current, A (default the DC current of the drive at ``t = 0``).
    """
    nf = P.free.size
    u = np.zeros(nf + 1)
    if initial == "standby":
        i_s = V_th(0.0) / (R_c + Rth(0.0)) if i0 is None else i0
        u[:nf], u[-1] = solve_static(P, i_s).A[P.free], i_s
    elif initial != "zero":
        raise ValueError(f"initial {initial!r}: expected 'zero' or 'standby'")
    return u


def run_transient(
    P: Problem,
    V_th: Callable[[float], float],
    R_c: float,
    R_th: float | Callable[[float], float],
    h: float,
    n_steps: int,
    scheme: str = "bdf2",
    initial: str = "zero",
    i0: float | None = None,
    snapshot_every: int = 0,
    force: bool = True,
    progress: Callable[[float], None] | None = None,
    L_end: float = 0.0,
) -> TransientResult:
    """Step the coupled field-circuit problem.

    Parameters
    ----------
    P : Problem
    V_th : callable
        Thevenin source voltage ``V_th(t)`` (V).
    R_c : float
        Coil resistance (ohm).
    R_th : float or callable
        Source resistance (ohm), or a piecewise-constant ``R_th(t)`` (a switching
        circuit: one factorisation per value, reused).
    h : float
        Time step (s).
    n_steps : int
    scheme : {"euler", "bdf2"}
    initial : {"zero", "standby"}
        Start from A = 0, i = 0, or from the static state at ``i0`` (default
        ``V_th(0) / (R_c + R_th)``).
    i0 : float, optional
        Stand-by current of ``initial = "standby"``, A.
    snapshot_every : int
        Keep the field every so many steps (0: only the first and last).
    force : bool
        Compute the eggshell force every step.
    progress : callable, optional
        Called with the fraction of steps done after each step.
    L_end : float
        End-turn inductance in series with the coil (H; 2.5-D option,
        :mod:`fem.end_effects`); its energy ``L_end i^2 / 2`` is counted in ``W_mag``.

    Returns
    -------
    TransientResult
        On ``KeyboardInterrupt`` the steps completed so far, ``interrupted = True``.
    """
    import scipy.sparse as sp

    f = P.free
    nf = f.size
    Rth = R_th if callable(R_th) else (lambda t, _r=float(R_th): _r)
    M_ff = P.M[f][:, f]
    c_f = P.c[f]
    Mx = sp.bmat([[M_ff, None], [sp.csr_matrix(P.k * c_f[None, :]), None]], format="csr")
    Mx.resize((nf + 1, nf + 1))
    if L_end:
        Mx = (Mx + sp.csr_matrix(([L_end], ([nf], [nf])), shape=Mx.shape)).tocsr()
    col = sp.csr_matrix(-c_f[:, None])

    def load(t):
        b = np.zeros(nf + 1)
        b[-1] = V_th(t)
        return b

    A_full = np.zeros(P.ndof)
    now = [0.0]  # time of the step being solved (for R_th(t) inside Newton)

    def full(u):
        A_full[f] = u[:nf]
        return A_full.copy()

    if P.nonlinear:

        def G(u):
            A = full(u)
            r = np.empty(nf + 1)
            r[:nf] = (P.stiffness(A) @ A)[f] - c_f * u[-1]
            r[-1] = (R_c + Rth(now[0])) * u[-1]
            return r

        def J(u):
            Kt = P.tangent(full(u))[f][:, f]
            R = R_c + Rth(now[0])
            return sp.bmat([[Kt, col], [None, sp.csr_matrix([[R]])]], format="csr")

        def load_nl(t):
            now[0] = t
            return load(t)

        stepper = Stepper(Mx, load_nl, G=G, J=J, scheme=scheme)
    else:
        K_ff = P.stiffness()[f][:, f]

        def Kx(t):
            R = R_c + Rth(t)
            return R, sp.bmat([[K_ff, col], [None, sp.csr_matrix([[R]])]], format="csr")

        stepper = Stepper(Mx, load, Kx=Kx, scheme=scheme)

    u0 = initial_unknowns(P, initial, V_th, Rth, R_c, i0)

    Q = eggshell_matrix(P) if force else None
    K_lin = None if P.nonlinear else P.stiffness()
    names = ("i", "V_sens", "psi", "phi", "f_m", "P_eddy", "W_mag", "P_ohm")
    cols = {k: np.zeros(n_steps + 1) for k in names}
    time = np.zeros(n_steps + 1)
    snaps = {}

    done = [0]

    def record(n, t, u, udot):
        A = full(u)
        Ad = full(udot)
        i = u[-1]
        time[n] = t
        psi = P.psi(A)
        cols["i"][n] = i
        cols["V_sens"][n] = V_th(t) - Rth(t) * i
        cols["psi"][n] = psi
        cols["phi"][n] = psi / P.N
        cols["f_m"][n] = float(A @ (Q @ A)) if force else np.nan
        cols["P_eddy"][n] = P.eddy_power(Ad)
        cols["W_mag"][n] = (
            0.5 * P.k * float(A @ (K_lin @ A)) if K_lin is not None else P.energy(A)
        ) + 0.5 * L_end * i * i
        cols["P_ohm"][n] = R_c * i * i
        if n == 0 or n == n_steps or (snapshot_every and n % snapshot_every == 0):
            snaps[n] = (t, A, Ad)
        done[0] = n
        if progress is not None and n:
            progress(n / n_steps)

    record(0, 0.0, u0, np.zeros_like(u0))
    from .motion import single_thread_blas

    try:
        with single_thread_blas():  # small BLAS calls inside SuperLU: threads only contend
            stepper.run(u0, h, n_steps, 0.0, record)
    except KeyboardInterrupt:
        res = TransientResult(time, cols, snaps, stepper.factorizations, stepper.newton_iterations)
        return res.truncated(done[0])
    return TransientResult(time, cols, snaps, stepper.factorizations, stepper.newton_iterations)
