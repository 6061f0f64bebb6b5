"""Coupled field - circuit - armature transient (the armature moves).

Per step ``t_n -> t_{n+1} = t0 + (n+1) h``:

1. mechanics with the latest force estimate (trapezoidal rule),
   ``m dv/dt = F_ex - f_m``, ``dx/dt = v``, with contact: at ``x = 0`` the armature stays
   while ``f_m >= F_ex``; reaching ``x = 0`` with ``v < 0`` is perfectly inelastic;
2. the field-circuit step (implicit Euler / BDF2 as in :mod:`fem.transient`) on the mesh
   at the new gap ``x0 + x``, solved by :class:`fem.motion.BandSolver` (one sparse LU
   per scheme coefficient and source resistance, a small dense Schur complement per gap,
   factorised or solved by a Neumann series from a nearby gap); per step one sparse
   solve (of the armature side only: the right-hand side's rows are declared, and the
   core side's right-hand side is the circuit row alone), the force as a quadratic form
   of the band solution (:class:`fem.motion.BandQuadratic`), only the conductors'
   unknowns recovered (the whole field at snapshot steps), ``W_mag`` from the field
   equation;
3. the force ``f_m(A_{n+1}, x_{n+1})`` (eggshell), and a corrector pass of 1.-2. with
   the trapezoidal mean force (``coupling_passes`` passes in all). With two passes and
   BDF2 the scheme is second order (against the lumped ODE with the FEM's own L(x):
   error 5e-4, 1.4e-4, 3.5e-5 of x_max at h = 0.2, 0.1, 0.05 ms).

Energy: ``V_sens i = R_c i^2 + P_eddy + dW_mag/dt + P_mech`` with ``P_mech = -f_m v``
(power the magnetic force delivers to the armature).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .activation import ActivationResult
from .assembly import Problem
from .motion import BandSolver, GapBand, _MatVec, single_thread_blas
from .moving_drive import ActivationDrive
from .timeloop import StepLog, as_function, bdf_coefficients, circuit_mass
from .transient import TransientResult, initial_unknowns

__all__ = ["run_moving", "mechanics", "coupled_passes", "MOVING_NAMES"]

#: the columns of a moving-armature transient
MOVING_NAMES = (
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


def mechanics(x: float, v: float, f_use: float, Fx: float, h: float, mass: float, held: bool):
    """One trapezoidal step of ``m dv/dt = F_ex - f_m``, ``dx/dt = v`` with contact.

    Returns ``(x_new, v_new)``: held (a spacer) keeps ``x`` at rest; reaching ``x <= 0``
    stops the armature there (perfectly inelastic, or held by the magnet).

    Parameters
    ----------
    x, v : float
        Opening (m) and velocity (m/s) at the start of the step.
    f_use : float
        Magnetic force of the step (N, > 0 attraction).
    Fx : float
        External force (N, > 0 pulls the armature away).
    h : float
        Time step, s.
    mass : float
        Armature mass, kg.
    held : bool
        The armature is held at ``x``.
    """
    v_new = v + h * (Fx - f_use) / mass
    x_new = x + 0.5 * h * (v + v_new)
    if held:  # held by a spacer
        return x, 0.0
    if x_new <= 0.0:  # contact: held, or inelastic impact
        return 0.0, 0.0
    return x_new, v_new


def coupled_passes(x, v, fm, Fx, h, mass, held, passes, field_at):
    """The mechanics-field passes of a step: mechanics with the force estimate, the field
    at the new opening, the trapezoidal mean force for the next pass.

    Returns ``(x_new, v_new, fm_new, f_use)`` of the last pass (``f_use`` the mean force
    the mechanics used, for ``P_mech``).

    Parameters
    ----------
    x, v, fm : float
        Opening (m), velocity (m/s) and magnetic force (N) at the start of the step.
    Fx : float
        External force of the step, N.
    h, mass : float
        Time step (s), armature mass (kg).
    held : bool
        The armature is held at ``x``.
    passes : int
        Mechanics-field passes (at least one).
    field_at : callable
        ``field_at(x_new, last) -> fm_new``: the field step at the opening ``x_new``
        (``last``: the final pass, whose solution the step keeps).
    """
    f_use = fm
    passes = max(1, passes)
    for p in range(passes):
        x_new, v_new = mechanics(x, v, f_use, Fx, h, mass, held)
        fm_new = field_at(x_new, p == passes - 1)
        f_use = 0.5 * (fm + fm_new)
    return x_new, v_new, fm_new, f_use


@dataclass
class _State:
    """What a moving step needs of the steps before: the kept unknowns (conductors and
    current) of the last two steps, their flux linkages, the whole solutions where a
    snapshot needs them, and the mechanics."""

    uk: np.ndarray
    uk_prev: np.ndarray
    psi: float
    psi_prev: float
    uf: np.ndarray | None
    uf_prev: np.ndarray | None
    x: float
    v: float
    fm: float


class _BandStep:
    """The linear field-circuit step at any gap: :class:`fem.motion.BandSolver` per scheme
    coefficient and source resistance, the force as quadratic forms of the band solution,
    only the conductors' unknowns and the current recovered (all of them on request)."""

    def __init__(self, P: Problem, R_c: float, L_end: float):
        import scipy.sparse as sp

        self.P, self.R_c, self.L_end = P, R_c, L_end
        self.band = band = GapBand(P)
        f = P.free
        nf = f.size
        self.f, self.nf = f, nf
        self.band_u = band.unknowns(P)

        def ext(K, R=0.0):
            Z = sp.csr_matrix((nf + 1, nf + 1))
            out = sp.bmat([[K[f][:, f], None], [None, sp.csr_matrix([[R]])]], format="csr")
            return out + Z

        self.Mx = circuit_mass(P, L_end)
        coup = sp.lil_matrix((nf + 1, nf + 1))
        coup[:nf, nf] = -P.c[f][:, None]
        self.coup = coup.tocsr()
        self.K1, self.K2, self.Kfix = ext(band.Kxx), ext(band.Kyy), ext(band.K_fixed)
        self.solvers: dict = {}
        # the eggshell force f_m = A.Q_fixed A + (g_ref/g)^2 A.Qyy A as quadratic forms of
        # the band solution (BandSolver.quadratic): no recovery of the field for the force
        self.Qf_u, self.Qy_u = ext(band.Q_fixed), ext(band.Qyy)
        # Per step only the unknowns the next step and the outputs need are recovered from
        # the band solution: the conductors (history, P_eddy, W_mag) and the current;
        # psi = k c.A as a functional of the solution (the circuit row of the history is
        # k c.(w1 A_n + w2 A_n-1) = w1 psi_n + w2 psi_n-1); the whole field only near
        # snapshots.
        Mfull = ext(P.M)
        self.keep = np.unique(np.r_[Mfull.tocoo().col, nf])
        self.Mb = _MatVec(Mfull[:, self.keep])  # field rows of Mx (circuit row: psi)
        self.M_k = _MatVec(Mfull[self.keep][:, self.keep])
        self.cw = np.zeros(nf + 1)
        self.cw[:nf] = P.c[f]
        self._A = np.zeros(P.ndof)
        self.clamp_on = False  # the suppression element conducts

    def full(self, u: np.ndarray) -> np.ndarray:
        """Nodal ``A`` (Wb/m) of the unknowns ``u`` (Dirichlet nodes 0)."""
        self._A[self.f] = u[: self.nf]
        return self._A.copy()

    def solver(self, alpha: float, R: float):
        """The band solver of ``alpha Mx + K(g) + circuit(R)`` and its two force forms."""
        import scipy.sparse as sp

        key = (round(alpha, 12), R)
        if key not in self.solvers:
            nf = self.nf
            Rm = sp.csr_matrix(([R], ([nf], [nf])), shape=(nf + 1, nf + 1))
            S = BandSolver(
                (alpha * self.Mx + self.Kfix + self.coup + Rm).tocsr(),
                self.K1,
                self.K2,
                self.band_u,
                grid=self.band.grid(self.P),
                rhs_rows=self.keep,  # b = Mb @ hist and the circuit row: zero elsewhere
            )
            S.rows(self.keep)  # set-up work, not per step
            self.solvers[key] = (S, S.quadratic(self.Qf_u), S.quadratic(self.Qy_u))
        return self.solvers[key]

    def rhs(self, st: _State, Vt: float, w1: float, w2: float):
        """History ``hist`` (kept unknowns) and the right-hand side ``b`` of a step."""
        hist = w1 * st.uk + (w2 * st.uk_prev if w2 else 0.0)
        b = self.Mb @ hist
        b[-1] = (w1 * st.psi + (w2 * st.psi_prev if w2 else 0.0)) + Vt
        if self.L_end:  # L_end di/dt: its history
            b[-1] += self.L_end * (w1 * st.uk[-1] + (w2 * st.uk_prev[-1] if w2 else 0.0))
        return hist, b

    def attempt(self, st: _State, Vt, Rt, euler, t, Fx, h, mass, held, passes, full_now):
        """The coupled step with the Thevenin pair ``(Vt, Rt)``, by implicit Euler (the
        first step, or after the suppression switched) or BDF2."""
        alpha, w1, w2 = bdf_coefficients(euler, h)
        hist, b = self.rhs(st, Vt, w1, w2)
        S, qf, qy = self.solver(alpha, self.R_c + Rt)
        y = S.prepare(b)  # gap-independent, once per step
        g_ref, x0 = self.band.g_ref, self.P.tm.geometry.x0
        kept: dict = {}

        def field_at(x_new, last):
            uB = S.band_solution((x0 + x_new) / g_ref, b, y)
            if last:  # predictor passes: the force only
                uf = S.recover(y, uB) if full_now else None
                kept["uk"] = uf[self.keep] if uf is not None else S.recover(y, uB, self.keep)
                kept["uf"], kept["psi"] = uf, self.P.k * S.functional(self.cw, y, uB)
            return qf(y, uB) + (g_ref / (x0 + x_new)) ** 2 * qy(y, uB)

        x_new, v_new, fm_new, f_use = coupled_passes(st.x, st.v, st.fm, Fx, h, mass, held, passes, field_at)
        return kept, x_new, v_new, fm_new, f_use, (alpha, w1, w2, hist)

    def row(self, uk, udk, psi, Vt, Rt, W=None) -> dict:
        """The field-circuit outputs of a step from its kept unknowns (``W_mag`` from the
        field equation: ``k A.K(g)A = i psi - k A.M dA/dt``, exact for the solved step)."""
        P, i = self.P, uk[-1]
        MAd = self.M_k @ udk
        W = 0.5 * (i * psi - P.k * float(uk @ MAd)) if W is None else W
        return {
            "i": i,
            "V_sens": Vt - Rt * i,
            "psi": psi,
            "phi": psi / P.N,
            "P_eddy": P.k * float(udk @ MAd),
            "W_mag": W + 0.5 * self.L_end * i * i,
            "P_ohm": self.R_c * i * i,
        }


def _suppressed_step(bs: _BandStep, st: _State, drive, clamp, euler, step_args):
    """A step with the suppression element: redone (by implicit Euler) in the new state
    when the element switches on or off. ``drive = (V_th, R_th)`` of the source; returns
    the step's results, the Thevenin pair the coil saw, whether the element conducts,
    and whether the next step must restart by implicit Euler."""
    Vs, Rs = drive
    on, restart = bs.clamp_on, False
    for _ in range(3):  # suppression: switch on or off and redo the step
        Vt, Rt = (-clamp, 0.0) if on else (Vs, Rs)
        got = bs.attempt(st, Vt, Rt, euler, *step_args)
        if clamp is None:
            break
        i_new = got[0]["uk"][-1]
        i_d = i_new - (Vs + clamp) / Rs  # diode current, A
        if not on and Vs - Rs * i_new < -clamp:
            on = True
        elif on and i_d < 0:
            on = False
        else:
            break
        # the circuit kinks at a switch: redo this step and start the next by implicit
        # Euler (BDF2's history assumes a smooth solution)
        euler, restart = True, True
    bs.clamp_on = on
    return got, Vt, Rt, restart


def _supply_columns(i: float, Vs: float, Rs: float, clamp, on: bool) -> dict:
    """``P_supp``, ``P_supply``, ``P_ext`` (W) of a step: the element's power while it
    conducts (the source then drives ``(V_th + clamp) / R_th``), else the coil current."""
    if on:
        i_s = (Vs + clamp) / Rs
        return {"P_supp": clamp * (i - i_s), "P_supply": Vs * i_s, "P_ext": Rs * i_s**2}
    return {"P_supp": 0.0, "P_supply": Vs * i, "P_ext": Rs * i**2}


def _circuit_drive(circuit, h: float, clamp, L_end: float):
    """The :class:`~fem.moving_drive.ActivationDrive` of a capacitor or inductor
    ``circuit`` (None for none or a direct activation, which ``V_th``/``R_th`` drive)."""
    if circuit is None or circuit.activation in ("none", "direct") or circuit.t_activate < 0:
        return None
    if clamp is not None or L_end:
        raise ValueError("capacitor or inductor activation with a clamp or L_end: not supported")
    return ActivationDrive(circuit, h)


def _activation_event(bs: _BandStep, drv, st: _State, n: int) -> tuple[_State, bool]:
    """Enter the activation at the grid time ``t_n`` if due: the capacitor at ``V_C0``, or
    the inductor's junction on the whole field there (the conductors' field kept, the
    current ``i_a``). Returns the state to step from and whether the activation began
    (the step then restarts by implicit Euler)."""
    if not drv.due(n):
        return st, False
    P, x0 = bs.P, bs.P.tm.geometry.x0
    assert st.uf is not None  # run_moving keeps the whole u_n before an activation
    A = bs.full(st.uf)
    got = drv.activate(n * drv.h, P, A, bs.band.K(x0 + st.x))
    if got is None:
        return st, True
    A_new, i_a = got
    uf = np.r_[A_new[bs.f], i_a]
    uk, psi, fm = uf[bs.keep], P.psi(A_new), bs.band.force(A_new, x0 + st.x)
    return _State(uk, uk, psi, psi, uf, uf, st.x, st.v, fm), True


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
    circuit=None,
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
        Called with the fraction of steps done (throttled).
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
    circuit : fem.activation.Circuit, optional
        A capacitor or inductor activation at ``circuit.t_activate``
        (:class:`fem.moving_drive.ActivationDrive`; linear materials, no clamp, no
        ``L_end``): the drive is then the circuit's (stand-by ``V_sup`` through ``Z_x``,
        the activation from the first grid time at or after ``t_activate``) and
        ``V_th``, ``R_th`` are not used.

    Returns
    -------
    TransientResult
        Columns as :func:`~fem.transient.run_transient` plus ``x, v, F_ex, P_mech``,
        ``P_supp`` (power into the suppression element, W), ``P_supply`` (``V_th`` times
        the source current, W) and ``P_ext`` (loss in ``R_th``, W);
        on ``KeyboardInterrupt`` the steps completed so far, ``interrupted = True``.
        With ``circuit``: an :class:`fem.activation.ActivationResult` (a ``v_C`` column,
        the books from the supply with ``E_mech``, the junction's ``spark``).
    """
    if P.nonlinear:
        from .dynamics_bh import run_moving_bh

        if clamp is not None or L_end or circuit is not None:
            raise ValueError("a suppression clamp, L_end or a circuit with B-H materials: not supported")
        args = (scheme, initial, i0, coupling_passes, snapshot_every, hold_until, progress)
        return run_moving_bh(P, V_th, R_c, R_th, F_ex, mass, h, n_steps, *args)
    drv = _circuit_drive(circuit, h, clamp, L_end)
    if drv is not None:
        V_th, R_th = drv.c.V_sup, drv.c.Z_x
    V_th, Rth = as_function(V_th), as_function(R_th)
    bs = _BandStep(P, R_c, L_end)
    log = StepLog(MOVING_NAMES + (("v_C",) if drv else ()), n_steps, h, snapshot_every, progress)
    u = initial_unknowns(P, initial, V_th, Rth, R_c, i0)
    x0, x = P.tm.geometry.x0, P.tm.geometry.x
    A = bs.full(u)
    st = _State(u[bs.keep], u[bs.keep], P.psi(A), P.psi(A), u, None, x, 0.0, bs.band.force(A, x0 + x))
    restart = False
    with log.guard(), single_thread_blas():
        row0 = bs.row(st.uk, np.zeros(bs.keep.size), st.psi, V_th(0.0), Rth(0.0), W=bs.band.energy(A, x0 + x))
        row0.update(f_m=st.fm, x=x, v=0.0, F_ex=F_ex(0.0), P_mech=0.0, P_supp=0.0, P_supply=0.0, P_ext=0.0)
        if drv is not None:
            row0["v_C"] = drv.v_C
        log.record(0, row0, lambda: (0.0, A, np.zeros(P.ndof), x))
        for n in range(n_steps):
            t = (n + 1) * h
            Fx, Vs, Rs = F_ex(t), V_th(t), Rth(t)
            # a snapshot at n+1, n+2 or n+3 needs the whole u_{n+1} (BDF2 history), and
            # an inductor junction at t_{n+1} the whole field there
            due = (n + 1, n + 2, n + 3)
            full_now = any(log.snapshot_due(m) for m in due if m <= n_steps) or bool(drv and drv.due(n + 1))
            # BDF2's history assumes a smooth solution: across the kink of a jump of the
            # drive (an activation) it is first order, so that step is implicit Euler; the
            # mechanics take F_ex at the step's midpoint (F_ex(t_n+1): first order under a
            # ramped load; a jump on the grid stays exact). docs/validation.md, "Step-converged
            # profiles"
            jump = n > 0 and (Vs != V_th(t - h) or Rs != Rth(t - h))
            euler = scheme == "euler" or n == 0 or restart or jump
            if drv is not None:
                st, act = _activation_event(bs, drv, st, n)
                euler = euler or act
                coeffs = bdf_coefficients(euler, h)
                Vs, Rs = drv.thevenin(coeffs, st.uk[-1], st.uk_prev[-1])
            step_args = (t, F_ex(t - 0.5 * h), h, mass, t <= hold_until, coupling_passes, full_now)
            got, Vt, Rt, restart = _suppressed_step(bs, st, (Vs, Rs), clamp, euler, step_args)
            kept, x_new, v_new, fm_new, f_use, (alpha, w1, w2, hist) = got
            p_mech = -f_use * (x_new - st.x) / h
            udk = alpha * kept["uk"] - hist
            if log.snapshot_due(n + 1):
                hist_f = w1 * st.uf + (w2 * st.uf_prev if w2 else 0.0)  # full before snaps
                snap = (t, bs.full(kept["uf"]), bs.full(alpha * kept["uf"] - hist_f), x_new)
            st = _State(kept["uk"], st.uk, kept["psi"], st.psi, kept["uf"], st.uf, x_new, v_new, fm_new)
            row = bs.row(st.uk, udk, st.psi, Vt, Rt)
            row.update(f_m=fm_new, x=x_new, v=v_new, F_ex=Fx, P_mech=p_mech)
            if drv is not None:
                drv.advance(coeffs, st.uk[-1])
                row.update(drv.columns(st.uk[-1]))
            else:
                row.update(_supply_columns(st.uk[-1], Vs, Rs, clamp, bs.clamp_on))
            log.record(n + 1, row, lambda: snap)  # noqa: B023  (called in this iteration)
    if drv is None:
        return log.result(len(bs.solvers), 0)
    extra = {"spark": drv.spark, "t_act": drv.t_act, "circuit": drv.c}
    return log.result(len(bs.solvers), 0, cls=ActivationResult, **extra)
