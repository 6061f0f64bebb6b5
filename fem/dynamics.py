"""Coupled field - circuit - armature transient (the armature moves).

Per step ``t_n -> t_{n+1} = t0 + (n+1) h``:

1. mechanics with the latest force estimate (trapezoidal rule),
   ``m dv/dt = F_ex - f_m``, ``dx/dt = v``, with contact: at ``x = 0`` the armature stays
   while ``f_m >= F_ex``; reaching ``x = 0`` with ``v < 0`` is perfectly inelastic;
2. the field-circuit step (implicit Euler / BDF2 as in :mod:`fem.transient`) on the mesh
   at the new gap ``x0 + x``, solved by :class:`fem.motion.BandSolver` (one sparse LU
   per scheme coefficient and source resistance, a small dense Schur complement per gap,
   factorised or solved by a Neumann series from a nearby gap); per step one sparse
   solve, the force as a quadratic form of the band solution
   (:class:`fem.motion.BandQuadratic`), only the conductors' unknowns recovered (the
   whole field at snapshot steps), ``W_mag`` from the field equation;
3. the force ``f_m(A_{n+1}, x_{n+1})`` (eggshell), and a corrector pass of 1.-2. with
   the trapezoidal mean force (``coupling_passes`` passes in all). With two passes and
   BDF2 the scheme is second order (against the lumped ODE with the FEM's own L(x):
   error 5e-4, 1.4e-4, 3.5e-5 of x_max at h = 0.2, 0.1, 0.05 ms).

Energy: ``V_sens i = R_c i^2 + P_eddy + dW_mag/dt + P_mech`` with ``P_mech = -f_m v``
(power the magnetic force delivers to the armature).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .assembly import Problem
from .motion import BandSolver, GapBand, _MatVec, single_thread_blas
from .transient import TransientResult, initial_unknowns

__all__ = ["run_moving"]


def run_moving(
    P: Problem,
    V_th: Callable,
    R_c: float,
    R_th,
    F_ex: Callable,
    mass: float,
    h: float,
    n_steps: int,
    scheme: str = "bdf2",
    initial: str = "standby",
    i0: float | None = None,
    coupling_passes: int = 2,
    snapshot_every: int = 0,
    hold_until: float = 0.0,
    progress: Callable[[float], None] | None = None,
    clamp: float | None = None,
    L_end: float = 0.0,
) -> TransientResult:
    """Step the moving-armature problem from the opening of ``P``'s geometry.

    Parameters
    ----------
    P : Problem
        Its geometry's ``x`` is the initial opening. With B-H materials the step is
        :func:`fem.dynamics_bh.run_moving_bh` (Newton per step).
    V_th, R_th : callable or float
        Thevenin drive (V) and source resistance (ohm, piecewise constant).
    R_c : float
        Coil resistance (ohm).
    F_ex : callable
        External force ``F_ex(t)`` (N, > 0 pulls the armature away).
    mass : float
        Armature mass (kg).
    h, n_steps, scheme, initial, i0, snapshot_every
        As in :func:`fem.transient.run_transient`.
    coupling_passes : int
        Mechanics-field passes per step (1: staggered, 2: predictor-corrector).
    hold_until : float
        The armature is held at its initial opening until this time (s), e.g. by a
        spacer, so that a run can start at an opening where ``f_m`` exceeds ``F_ex``.
    progress : callable, optional
        Called with the fraction of steps done after each step.
    clamp : float, optional
        Suppression element across the coil (V, > 0): a freewheel diode with this
        forward drop or a unidirectional clamp at this voltage. While it conducts the
        coil sees the Thevenin pair ``(-clamp, 0)`` (``V_sens = -clamp``) and the source
        drives ``(V_th + clamp) / R_th`` into it; it turns on when ``V_sens`` would fall
        below ``-clamp`` and off when its current ``i - (V_th + clamp) / R_th`` would
        turn negative (the step is redone in the new state). B-H materials: not
        supported with a clamp.
    L_end : float
        End-turn inductance in series with the coil (H; linear materials), its energy
        counted in ``W_mag``.

    Returns
    -------
    TransientResult
        Columns as :func:`~fem.transient.run_transient` plus ``x, v, F_ex, P_mech``,
        ``P_supp`` (power into the suppression element, W), ``P_supply`` (``V_th`` times
        the source current, W) and ``P_ext`` (loss in ``R_th``, W);
        on ``KeyboardInterrupt`` the steps completed so far, ``interrupted = True``.
    """
    import scipy.sparse as sp

    if P.nonlinear:
        from .dynamics_bh import run_moving_bh

        if clamp is not None or L_end:
            raise ValueError("a suppression clamp or L_end with B-H materials: not supported")
        return run_moving_bh(
            P,
            V_th,
            R_c,
            R_th,
            F_ex,
            mass,
            h,
            n_steps,
            scheme,
            initial,
            i0,
            coupling_passes,
            snapshot_every,
            hold_until,
            progress,
        )
    geom = P.tm.geometry
    x0 = geom.x0
    band = GapBand(P)
    Rth = R_th if callable(R_th) else (lambda t, _r=float(R_th): _r)
    f = P.free
    nf = f.size
    band_u = band.unknowns(P)
    M_ff = P.M[f][:, f]
    c_f = P.c[f]

    def ext(K, R=0.0):
        Z = sp.csr_matrix((nf + 1, nf + 1))
        out = sp.bmat([[K[f][:, f], None], [None, sp.csr_matrix([[R]])]], format="csr")
        return out + Z

    Mx = sp.bmat([[M_ff, None], [sp.csr_matrix(P.k * c_f[None, :]), None]], format="csr")
    Mx.resize((nf + 1, nf + 1))
    if L_end:
        Mx = (Mx + sp.csr_matrix(([L_end], ([nf], [nf])), shape=Mx.shape)).tocsr()
    coup = sp.lil_matrix((nf + 1, nf + 1))
    coup[:nf, nf] = -c_f[:, None]
    coup = coup.tocsr()
    K1, K2 = ext(band.Kxx), ext(band.Kyy)
    Kfix = ext(band.K_fixed)
    solvers = {}

    def solver(alpha, R):
        key = (round(alpha, 12), R)
        if key not in solvers:
            Rm = sp.csr_matrix(([R], ([nf], [nf])), shape=(nf + 1, nf + 1))
            S = BandSolver((alpha * Mx + Kfix + coup + Rm).tocsr(), K1, K2, band_u)
            S.rows(keep)  # set-up work, not per step
            solvers[key] = (S, S.quadratic(Qf_u), S.quadratic(Qy_u))
        return solvers[key]

    A_full = np.zeros(P.ndof)
    # the eggshell force f_m = A.Q_fixed A + (g_ref/g)^2 A.Qyy A as quadratic forms of the
    # band solution (BandSolver.quadratic): no recovery of the field for the force
    Qf_u, Qy_u = ext(band.Q_fixed), ext(band.Qyy)

    # Per step only the unknowns the next step and the outputs need are recovered from
    # the band solution: the conductors (history, P_eddy, W_mag) and the current;
    # psi = k c.A as a functional of the solution (the circuit row of the history is
    # k c.(w1 A_n + w2 A_n-1) = w1 psi_n + w2 psi_n-1); the whole field only near
    # snapshots.
    Mfull = ext(P.M)
    keep = np.unique(np.r_[Mfull.tocoo().col, nf])
    Mb = _MatVec(Mfull[:, keep])  # field rows of Mx (circuit row: psi)
    M_k = _MatVec(Mfull[keep][:, keep])
    cw = np.zeros(nf + 1)
    cw[:nf] = c_f

    def full(u):
        A_full[f] = u[:nf]
        return A_full.copy()

    u = initial_unknowns(P, initial, V_th, Rth, R_c, i0)

    names = (
        "i",
        "V_sens",
        "psi",
        "phi",
        "f_m",
        "P_eddy",
        "W_mag",
        "P_ohm",
        "x",
        "v",
        "F_ex",
        "P_mech",
        "P_supp",
        "P_supply",
        "P_ext",
    )
    clamp_on = restart = False
    cols = {k: np.zeros(n_steps + 1) for k in names}
    time = np.zeros(n_steps + 1)
    snaps = {}
    x, v = geom.x, 0.0
    A = full(u)
    fm = band.force(A, x0 + x)

    def snap_step(n):
        return n == 0 or n == n_steps or bool(snapshot_every and n % snapshot_every == 0)

    # a snapshot at n, n+1 or n+2 needs the whole u_n (BDF2 history)
    need_full = [any(snap_step(m) for m in (n, n + 1, n + 2) if m <= n_steps) for n in range(n_steps + 1)]

    def record(n, t, uk, udk, psi, x, v, fm, p_mech, Fx, Vt, Rt, W=None):
        """Output row n from the kept unknowns (W_mag from the field equation:
        k A.K(g)A = i psi - k A.M dA/dt, exact for the solved step)."""
        i = uk[-1]
        MAd = M_k @ udk
        c = cols
        time[n] = t
        c["i"][n], c["V_sens"][n], c["psi"][n], c["phi"][n] = i, Vt - Rt * i, psi, psi / P.N
        c["f_m"][n], c["P_eddy"][n] = fm, P.k * float(udk @ MAd)
        c["W_mag"][n] = (0.5 * (i * psi - P.k * float(uk @ MAd)) if W is None else W) + 0.5 * L_end * i * i
        c["P_ohm"][n] = R_c * i * i
        c["x"][n], c["v"][n], c["F_ex"][n], c["P_mech"][n] = x, v, Fx, p_mech

    done = 0
    try:
        with single_thread_blas():
            uk = u[keep]
            psi = P.psi(A)
            record(
                0,
                0.0,
                uk,
                np.zeros(keep.size),
                psi,
                x,
                v,
                fm,
                0.0,
                F_ex(0.0),
                V_th(0.0),
                Rth(0.0),
                W=band.energy(A, x0 + x),
            )
            snaps[0] = (0.0, A, np.zeros(P.ndof), x)
            uf, uf_prev = u, None  # full solutions of the last two steps (or None)
            uk_prev, psi_prev = uk, psi  # unused at the first step (w2 = 0)
            for n in range(n_steps):
                t = (n + 1) * h
                Fx = F_ex(t)
                full_now = need_full[n + 1]

                # attempt is called only within this iteration: its loop variables are current
                def attempt(Vt, Rt, euler):
                    """The coupled step with the Thevenin pair (Vt, Rt), by implicit Euler
                    (the first step, or after the suppression switched) or BDF2."""
                    if euler:
                        alpha, w1, w2 = 1.0 / h, 1.0 / h, 0.0
                    else:
                        alpha, w1, w2 = 1.5 / h, 2.0 / h, -0.5 / h
                    hist = w1 * uk + (w2 * uk_prev if w2 else 0.0)  # noqa: B023
                    b = Mb @ hist
                    b[-1] = (w1 * psi + (w2 * psi_prev if w2 else 0.0)) + Vt  # noqa: B023
                    if L_end:  # L_end di/dt: its history
                        b[-1] += L_end * (w1 * uk[-1] + (w2 * uk_prev[-1] if w2 else 0.0))  # noqa: B023
                    S, qf, qy = solver(alpha, R_c + Rt)
                    f_use = fm  # noqa: B023
                    y = S.prepare(b)  # gap-independent, once per step
                    passes = max(1, coupling_passes)
                    for p in range(passes):
                        v_new = v + h * (Fx - f_use) / mass  # noqa: B023
                        x_new = x + 0.5 * h * (v + v_new)  # noqa: B023
                        if t <= hold_until:  # held by a spacer  # noqa: B023
                            x_new, v_new = x, 0.0  # noqa: B023
                        elif x_new <= 0.0:  # contact: held, or inelastic impact
                            x_new, v_new = 0.0, 0.0
                        s_gap = (x0 + x_new) / band.g_ref
                        uB = S.band_solution(s_gap, b, y)
                        fm_new = qf(y, uB) + (band.g_ref / (x0 + x_new)) ** 2 * qy(y, uB)
                        if p == passes - 1:  # predictor passes: the force only
                            if full_now:  # noqa: B023
                                uf_new = S.recover(y, uB)
                                uk_new = uf_new[keep]
                            else:
                                uf_new = None
                                uk_new = S.recover(y, uB, keep)
                            psi_new = P.k * S.functional(cw, y, uB)
                        f_use = 0.5 * (fm + fm_new)  # noqa: B023
                    return (uk_new, uf_new, psi_new, x_new, v_new, fm_new, f_use, alpha, w1, w2, hist)

                Vs_, Rs_ = V_th(t), Rth(t)
                euler = scheme == "euler" or n == 0 or restart
                restart = False
                for _ in range(3):  # suppression: switch on or off and redo the step
                    if clamp_on:
                        assert clamp is not None  # clamp_on is only set with a suppression element
                        Vt, Rt = -clamp, 0.0
                    else:
                        Vt, Rt = Vs_, Rs_
                    (uk_new, uf_new, psi_new, x_new, v_new, fm_new, f_use, alpha, w1, w2, hist) = attempt(
                        Vt, Rt, euler
                    )
                    if clamp is None:
                        break
                    i_d = uk_new[-1] - (Vs_ + clamp) / Rs_  # diode current, A
                    if not clamp_on and Vs_ - Rs_ * uk_new[-1] < -clamp:
                        clamp_on = True
                    elif clamp_on and i_d < 0:
                        clamp_on = False
                    else:
                        break
                    # the circuit kinks at a switch: redo this step and start the next
                    # by implicit Euler (BDF2's history assumes a smooth solution)
                    euler, restart = True, True
                p_mech = -f_use * (x_new - x) / h
                udk = alpha * uk_new - hist
                if snap_step(n + 1):
                    hist_f = w1 * uf + (w2 * uf_prev if w2 else 0.0)  # full before snaps
                    snaps[n + 1] = (t, full(uf_new), full(alpha * uf_new - hist_f), x_new)
                uk_prev, uk = uk, uk_new
                psi_prev, psi = psi, psi_new
                uf_prev, uf = uf, uf_new
                x, v, fm = x_new, v_new, fm_new
                record(n + 1, t, uk, udk, psi, x, v, fm, p_mech, Fx, Vt, Rt)
                if clamp_on:
                    i_s = (Vs_ + clamp) / Rs_
                    cols["P_supp"][n + 1] = clamp * (uk[-1] - i_s)
                    cols["P_supply"][n + 1], cols["P_ext"][n + 1] = Vs_ * i_s, Rs_ * i_s**2
                else:
                    i_s = uk[-1]
                    cols["P_supply"][n + 1], cols["P_ext"][n + 1] = Vs_ * i_s, Rs_ * i_s**2
                done = n + 1
                if progress is not None:
                    progress(done / n_steps)
    except KeyboardInterrupt:
        return TransientResult(time, cols, snaps, len(solvers), 0).truncated(done)
    return TransientResult(time, cols, snaps, len(solvers), 0)
