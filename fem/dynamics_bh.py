"""Moving armature with B-H materials: Newton per step on the moving gap band.

The mesh moves as in :mod:`fem.motion`: the armature and the air below it translate,
only the gap band (air) stretches. So the nonlinear parts (core and armature) keep
their element shapes and the stiffness splits exactly into

    K(A, g) = K_iron(A) + s K_xx + K_yy / s,      s = g / g_ref,

with ``K_iron(A) = K(A) - K_xx - K_yy`` assembled on the reference mesh (the band's air
is linear, so its reference share is ``K_xx + K_yy``) and the band matrices of
:class:`fem.motion.GapBand`. The eggshell force (its shell's gradient lies in air) and
the band's energy are :class:`~fem.motion.GapBand`'s; the iron's energy is
``k int w(B)`` of the reference mesh minus the band's reference share.

Per step the mechanics (trapezoidal, contact, ``coupling_passes`` predictor-corrector
passes) are those of :func:`fem.dynamics.run_moving`; the field-circuit step at the new
gap solves

    alpha Mx u + G(u, s) = Mx hist + (0, V_th),   G = (K(A, g) A - c i, (R_c + R_th) i)

with the Jacobian ``alpha Mx + (K_iron'(A) + s K_xx + K_yy / s, -c; 0, R)`` (``K_iron'``
the tangent of :meth:`fem.assembly.Problem.tangent`) in one of two ways:

* ``newton="chord"`` (default): :class:`fem.band_chord.BandChord`, the tangent frozen
  at an earlier iterate so that :class:`~fem.motion.BandSolver` (one sparse LU for any
  gap) solves every iteration, re-taken by its rule (an iteration contracting less than
  0.3, a new scheme coefficient or resistance), the B-H regions assembled with numpy
  (:class:`fem.iron.IronPart`). The last pass is iterated to ``newton_tol``; the
  passes before it (predictors of the step's mean force) take one iteration. Every
  pass starts from the B-H defect extrapolated in time (cubic through the last four
  steps with the same tangent), so they share one sparse solve;
* ``newton="full"``: :class:`BandNewton`, the exact Jacobian and one sparse LU per
  iteration, every pass iterated from the previous one (the loop before, kept as the
  reference: ``tests/fem/test_fem_moving_bh.py`` checks the chord loop against it).

The iterations of the last pass of every step are in the column ``newton_it``, the
relative residuals of every iteration in :attr:`MovingBHResult.residuals`, their kind
(Newton step or chord step) in :attr:`MovingBHResult.kinds`: a Newton step's residual is
about the square of the one before (in units of the first), a chord step's a constant
fraction of it. ``benchmarks/fem_moving_bh_step.py`` measures the cost.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .assembly import Problem
from .band_chord import BandChord
from .dynamics import MOVING_NAMES, coupled_passes
from .motion import GapBand, single_thread_blas
from .timeloop import StepLog, TransientResult, as_function, bdf_coefficients
from .transient import initial_unknowns

__all__ = ["MovingBHResult", "BandNewton", "run_moving_bh", "EXTRAPOLATION_ORDER"]

#: degree of the polynomial in time through the last steps' B-H defects that starts the
#: first iteration of a step (:class:`~fem.band_chord.BandChord`)
EXTRAPOLATION_ORDER = 3


def _jump(n: int, t: float, h: float, V_th, Rth) -> bool:
    """Whether the drive jumps between ``t - h`` and ``t`` (s): BDF2's history is first
    order across the kink, so that step is implicit Euler (as :func:`fem.dynamics.run_moving`)."""
    return n > 0 and (V_th(t) != V_th(t - h) or Rth(t) != Rth(t - h))


@dataclass
class MovingBHResult(TransientResult):
    """:class:`~fem.transient.TransientResult` plus the Newton residual history.

    ``residuals[n]`` lists the relative residual norms (-) of the Newton iterations of
    the last coupling pass of step ``n + 1`` (the first entry: before any iteration).

    Parameters
    ----------
    time : ndarray
        Record times, s.
    columns : dict
        ``{name: ndarray}`` of the recorded quantities (as
        :func:`fem.dynamics.run_moving`, plus ``newton_it``).
    snapshots : dict
        ``{step: (t, A, dA/dt, x)}`` of the kept fields.
    factorizations : int
        Sparse factorisations of the run.
    newton_iterations : int
        Newton iterations of the run.
    interrupted : bool
        True when the run stopped early (Ctrl-C) and the records end there.
    residuals : list
        Per step, the relative residual norms (-) of the last coupling pass.
    kinds : list
        Per step, per iteration of the last coupling pass: ``"N"`` (a Newton step: the
        tangent taken at that iterate) or ``"c"`` (a chord step with an older tangent).
    step_iterations : list
        Per step, the Newton iterations of all its coupling passes.
    """

    residuals: list = field(default_factory=list)
    kinds: list = field(default_factory=list)
    step_iterations: list = field(default_factory=list)


class BandNewton:
    """Newton solver of the field-circuit step of a nonlinear problem at any gap.

    Parameters
    ----------
    P : Problem
        Nonlinear materials; assembled at its geometry's opening (the reference gap).
    band : GapBand
    R_c : float
        Coil resistance (ohm).
    tol : float
        Relative residual (-) at which Newton stops.
    maxit : int
        Largest number of iterations per solve.
    """

    def __init__(self, P: Problem, band: GapBand, R_c: float, tol: float = 1e-10, maxit: int = 25):
        import scipy.sparse as sp

        self.P, self.band, self.R_c, self.tol, self.maxit = P, band, R_c, tol, maxit
        f = P.free
        self.f, self.nf = f, f.size
        self.c_f = P.c[f]
        Mx = sp.bmat([[P.M[f][:, f], None], [sp.csr_matrix(P.k * self.c_f[None, :]), None]], format="csr")
        Mx.resize((self.nf + 1, self.nf + 1))
        self.Mx = Mx
        self.Kxx, self.Kyy = band.Kxx.tocsr(), band.Kyy.tocsr()
        self._A = np.zeros(P.ndof)
        self._K = None
        self.factorizations = 0

    def full(self, u: np.ndarray) -> np.ndarray:
        """Nodal ``A`` (Wb/m) of the unknowns ``u`` (Dirichlet nodes 0).

        Parameters
        ----------
        u : ndarray
            Unknowns ``(A_free, i)``: free nodal ``A`` (Wb/m) and coil current (A).
        """
        self._A[self.f] = u[: self.nf]
        return self._A.copy()

    def _band(self, s: float):
        return s * self.Kxx + self.Kyy / s

    def _stiffness(self, A):
        """``K(A)`` on the reference mesh, cached for the last ``A`` (the residual and
        the Jacobian of one iterate need it both)."""
        if self._K is None or not np.array_equal(self._K[0], A):
            self._K = (A, self.P.stiffness(A))
        return self._K[1]

    def residual(self, u, alpha, b, s, R):
        """``alpha Mx u + G(u, s) - b``.

        Parameters
        ----------
        u : ndarray
            Unknowns ``(A_free, i)``: free nodal ``A`` (Wb/m) and coil current (A).
        alpha : float
            Leading coefficient of the time scheme (1/s): ``1/h`` (implicit Euler) or
            ``1.5/h`` (BDF2).
        b : ndarray
            Right-hand side of the step (history terms and the drive voltage).
        s : float
            Gap ratio (-): the gap over the band's reference gap ``g_ref``.
        R : float
            Resistance of the circuit loop (ohm): coil plus source.
        """
        A = self.full(u)
        K = self._stiffness(A) - self.Kxx - self.Kyy + self._band(s)
        r = alpha * (self.Mx @ u) - b
        r[: self.nf] += (K @ A)[self.f] - self.c_f * u[-1]
        r[-1] += R * u[-1]
        return r

    def tangent(self, A):
        """Jacobian of ``K(A) A`` on the reference mesh (as
        :meth:`fem.assembly.Problem.tangent`, reusing the cached ``K(A)``).

        Parameters
        ----------
        A : ndarray
            Nodal ``A`` (Wb/m) of all degrees of freedom.
        """
        from skfem import asm

        from .assembly import newton_term

        P = self.P
        J = asm(newton_term, P.basis, dnu=P._per_region("dnu_db2", P.b2(A)), a=P.basis.interpolate(A))
        return self._stiffness(A) + J

    def jacobian(self, u, alpha, s, R):
        """Exact Jacobian of :meth:`residual` (sparse).

        Parameters
        ----------
        u : ndarray
            Unknowns ``(A_free, i)``: free nodal ``A`` (Wb/m) and coil current (A).
        alpha : float
            Leading coefficient of the time scheme (1/s): ``1/h`` (implicit Euler) or
            ``1.5/h`` (BDF2).
        s : float
            Gap ratio (-): the gap over the band's reference gap ``g_ref``.
        R : float
            Resistance of the circuit loop (ohm): coil plus source.
        """
        import scipy.sparse as sp

        f = self.f
        T = (self.tangent(self.full(u)) - self.Kxx - self.Kyy + self._band(s))[f][:, f]
        G = sp.bmat([[T, sp.csr_matrix(-self.c_f[:, None])], [None, sp.csr_matrix([[R]])]], format="csr")
        return alpha * self.Mx + G

    def solve(self, u0, alpha, b, s, R):
        """Newton from ``u0``; returns ``(u, relative residuals)``.

        Parameters
        ----------
        u0 : array_like
            Initial iterate of the unknowns ``(A_free, i)`` (Wb/m, A).
        alpha : float
            Leading coefficient of the time scheme (1/s): ``1/h`` (implicit Euler) or
            ``1.5/h`` (BDF2).
        b : ndarray
            Right-hand side of the step (history terms and the drive voltage).
        s : float
            Gap ratio (-): the gap over the band's reference gap ``g_ref``.
        R : float
            Resistance of the circuit loop (ohm): coil plus source.

        Raises
        ------
        ArithmeticError
            If the residual does not fall below ``tol`` in ``maxit`` iterations.
        """
        from scipy.sparse.linalg import splu

        u = np.array(u0, float)
        scale = np.linalg.norm(b) + 1e-300
        hist = []
        for _ in range(self.maxit + 1):
            r = self.residual(u, alpha, b, s, R)
            hist.append(float(np.linalg.norm(r) / scale))
            if hist[-1] <= self.tol:
                return u, hist
            # minimum degree on A^T + A: the Jacobian is symmetric but for the circuit
            # row and column (measured: half the fill and time of the default COLAMD)
            lu = splu(
                self.jacobian(u, alpha, s, R).tocsc(),
                permc_spec="MMD_AT_PLUS_A",
                options=dict(SymmetricMode=True),
            )
            u = u - lu.solve(r)
            self.factorizations += 1
        raise ArithmeticError(f"Newton did not converge at gap ratio {s:g} (residuals {hist[-3:]})")

    def energy(self, A, s: float) -> float:
        """Magnetic energy of the full model at the gap ``s g_ref`` (J).

        Parameters
        ----------
        A : ndarray
            Nodal ``A`` (Wb/m) of all degrees of freedom.
        s : float
            Gap ratio (-): the gap over the band's reference gap ``g_ref``.
        """
        ref = 0.5 * self.P.k * float(A @ ((self.Kxx + self.Kyy) @ A))
        return self.P.energy(A) - ref + 0.5 * self.P.k * float(A @ (self._band(s) @ A))


def run_moving_bh(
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
    newton_tol: float = 1e-10,
    newton: str = "chord",
    predictor: str = "auto",
) -> MovingBHResult:
    """Step the moving-armature problem with B-H materials.

    Parameters
    ----------
    P : Problem
        B-H materials; its geometry's ``x`` is the initial opening.
    V_th, R_th : callable or float
        Thevenin drive (V) and source resistance (ohm, piecewise constant).
    R_c : float
        Coil resistance (ohm).
    F_ex : callable
        External force ``F_ex(t)`` (N, > 0 pulls the armature away).
    mass : float
        Armature mass (kg).
    h, n_steps, scheme, initial, i0, snapshot_every
        Time step (s), number of steps, ``"bdf2"`` or ``"euler"``, ``"standby"`` or
        ``"zero"``, stand-by current (A), snapshot interval (steps), as in
        :func:`fem.dynamics.run_moving`.
    coupling_passes : int
        Mechanics-field passes per step.
    hold_until : float
        The armature is held at its initial opening until this time (s).
    progress : callable, optional
        Called with the fraction of steps done after each step.
    newton_tol : float
        Relative residual at which Newton stops (-).
    newton : {"chord", "full"}
        ``"chord"``: :class:`fem.band_chord.BandChord` (frozen tangent on the band
        solver, refactorised by its rule); ``"full"``: :class:`BandNewton` (exact
        Jacobian, one sparse LU per iteration; the reference).
    predictor : {"auto", "chord", "solve"}
        ``newton="chord"``: the passes before the last (predictors of the step's mean
        force) take one chord iteration (``"chord"``; the last pass is iterated to
        ``newton_tol``), are iterated to ``newton_tol`` too (``"solve"``, as
        ``newton="full"`` does), or take one iteration and the step's passes are redone
        iterated when the last pass's first iteration, which shares the predictor's
        right-hand side, did not reach ``newton_tol`` (``"auto"``).

    Returns
    -------
    MovingBHResult
        Columns as :func:`fem.dynamics.run_moving`, plus ``newton_it`` (Newton
        iterations of the last coupling pass per step).
    """
    if newton not in ("chord", "full"):
        raise ValueError(f"newton {newton!r}: expected 'chord' or 'full'")
    if predictor not in ("auto", "chord", "solve"):
        raise ValueError(f"predictor {predictor!r}: expected 'auto', 'chord' or 'solve'")
    args = (P, V_th, R_c, as_function(R_th), F_ex, mass, h, n_steps, scheme)
    rest = (initial, i0, coupling_passes, snapshot_every, hold_until, progress, newton_tol, predictor)
    return (_run_chord if newton == "chord" else _run_full)(*args, *rest)


def _run_full(
    P, V_th, R_c, Rth, F_ex, mass, h, n_steps, scheme, initial, i0, passes, snap, hold, progress, tol, pred
):
    """The moving B-H loop with :class:`BandNewton` (exact Jacobian per iteration)."""
    band = GapBand(P, nonlinear=True)
    nw = BandNewton(P, band, R_c, tol=tol)
    x0 = P.tm.geometry.x0
    log = StepLog(MOVING_NAMES[:12] + ("newton_it",), n_steps, h, snap, progress)
    u = initial_unknowns(P, initial, V_th, Rth, R_c, i0)
    x, v = P.tm.geometry.x, 0.0
    A = nw.full(u)
    fm = band.force(A, x0 + x)
    res_hist: list = []
    its: list = []

    def row(u, ud, fm, p_mech, Fx, Vt, Rt, iterations):
        A, i = nw.full(u), u[-1]
        psi, W = P.psi(A), nw.energy(A, (x0 + x) / band.g_ref)
        eddy = P.eddy_power(nw.full(ud))
        return [i, Vt - Rt * i, psi, psi / P.N, fm, eddy, W, R_c * i * i, x, v, Fx, p_mech, iterations]

    u_prev = u
    with log.guard():
        log.record(
            0,
            row(u, 0 * u, fm, 0.0, F_ex(0.0), V_th(0.0), Rth(0.0), 0),
            lambda: (0.0, A, np.zeros_like(A), x),
        )
        for n in range(n_steps):
            t = (n + 1) * h
            Vt, Rt, Fx = V_th(t), Rth(t), F_ex(t)
            alpha, w1, w2 = bdf_coefficients(scheme == "euler" or n == 0 or _jump(n, t, h, V_th, Rth), h)
            hist = w1 * u + (w2 * u_prev) if w2 else w1 * u + 0.0
            b = nw.Mx @ hist
            b[-1] += Vt
            pas: dict = {"u": u}

            def field_at(x_new, last):
                pas["u"], pas["rh"] = nw.solve(pas["u"], alpha, b, (x0 + x_new) / band.g_ref, R_c + Rt)  # noqa: B023
                pas["its"] = pas.get("its", 0) + len(pas["rh"]) - 1  # noqa: B023
                return band.force(nw.full(pas["u"]), x0 + x_new)  # noqa: B023

            Fm = F_ex(t - 0.5 * h)  # the mechanics' load at the step's midpoint (as fem.dynamics)
            x_new, v_new, fm, f_use = coupled_passes(x, v, fm, Fm, h, mass, t <= hold, passes, field_at)
            p_mech = -f_use * (x_new - x) / h
            res_hist.append(pas["rh"])
            its.append(pas["its"])
            u_prev, u, x, v = u, pas["u"], x_new, v_new
            ud = alpha * u - hist
            log.record(
                n + 1,
                row(u, ud, fm, p_mech, Fx, Vt, Rt, len(pas["rh"]) - 1),
                lambda: (t, nw.full(u), nw.full(ud), x),  # noqa: B023  (called in this iteration)
            )
    res = log.result(
        nw.factorizations,
        0,
        MovingBHResult,
        residuals=res_hist,
        kinds=[["N"] * (len(r) - 1) for r in res_hist],
        step_iterations=its,
    )
    res.newton_iterations = int(res.columns["newton_it"].sum())
    return res


#: weights of the extrapolation in time of the B-H defect from the last 1..4 steps
#: (newest first: exact for polynomials of degree 0..3 in t)
_EXTRAPOLATION = {1: (1.0,), 2: (2.0, -1.0), 3: (3.0, -3.0, 1.0), 4: (4.0, -6.0, 4.0, -1.0)}


def _extrapolated(ds: list, order: int):
    """The defect of the next step extrapolated in time from those of the last steps
    (``(tangent number, d)``, newest first) that share the current tangent, with at
    most ``order + 1`` of them (``None`` without any)."""
    same = []
    for d in ds[: order + 1]:
        if d is None or d[0] != ds[0][0]:
            break
        same.append(d)
    if not same:
        return None
    w = _EXTRAPOLATION[len(same)]
    return (same[0][0], sum(wk * dk[1] for wk, dk in zip(w, same)))


def _chord_step(ch, st: dict, alpha, w1, w2, Vt, R, held, Fx, h, mass, passes, need_whole, predictor):
    """One moving step with :class:`~fem.band_chord.BandChord`: the history and the
    right-hand side on the kept unknowns, the predictor passes, the last pass (iterated
    to the tolerance), the kept solution.

    ``predictor``: ``"chord"`` one chord iteration per predictor pass (for its force);
    ``"solve"`` iterated to the tolerance; ``"auto"`` one iteration, and the passes
    redone iterated to the tolerance (from the iterate just found) when the last pass's
    first iteration, which shares the predictor's right-hand side, was not converged
    (so neither was the predictor's force)."""
    hist = w1 * st["uk"] + (w2 * st["uk_prev"] if w2 else 0.0)
    b = ch.Mx_k @ hist
    b[-1] += Vt
    g_ref, x0 = ch.band.g_ref, ch.P.tm.geometry.x0
    # every pass's first iteration starts from the B-H defect extrapolated in time: the
    # passes share one sparse solve (their right-hand side), as in the linear step
    d_start = _extrapolated(st["d"], EXTRAPOLATION_ORDER) if w2 else None
    out: dict = {"its": 0, "redone": False, "pred": 0}

    def field_at(x_new, last):
        s = (x0 + x_new) / g_ref
        if not last and mode == "chord":
            f, k = ch.predict(alpha, b, s, R, d_start)
            out["its"] += k
            return f
        tangents = ch.factorizations
        # after a predictor iterated to the tolerance the last pass starts from its
        # solution and takes at least one iteration (kept as it is, a start just below
        # the tolerance would bias the step, and the bias accumulates over the steps)
        after = last and mode == "solve" and out["pred"] > 0
        # "auto": the last pass probes one iteration first (converged, or the step redone)
        probe = 1 if predictor == "auto" and not out["redone"] and passes > 1 else None
        d0 = None if after or out["redone"] else d_start  # a redo starts from the probe
        out["uk"], out["rh"], out["kinds"] = ch.solve(alpha, b, s, R, d0, int(after), probe)
        out["its"] += len(out["kinds"])
        out["pred"] = 0 if last else out["pred"] + len(out["kinds"])
        out["one"] = out["rh"][-1] <= ch.tol and len(out["kinds"]) <= 1 and ch.factorizations == tangents
        return ch.force(out["uk"], s)

    mode = "solve" if predictor == "solve" else "chord"
    x_new, v_new, fm, f_use = coupled_passes(st["x"], st["v"], st["fm"], Fx, h, mass, held, passes, field_at)
    if predictor == "auto" and passes > 1 and not out["one"]:
        mode, out["redone"] = "solve", True
        x_new, v_new, fm, f_use = coupled_passes(
            st["x"], st["v"], st["fm"], Fx, h, mass, held, passes, field_at
        )
    out.update(x=x_new, v=v_new, fm=fm, p_mech=-f_use * (x_new - st["x"]) / h, udk=alpha * out["uk"] - hist)
    out["whole"] = ch.whole() if need_whole else None
    return out


def _run_chord(
    P, V_th, R_c, Rth, F_ex, mass, h, n_steps, scheme, initial, i0, passes, snap, hold, progress, tol, pred
):
    """The moving B-H loop with :class:`~fem.band_chord.BandChord` (frozen tangent)."""
    band = GapBand(P, nonlinear=True)
    ch = BandChord(P, band, R_c, tol=tol)
    x0, g_ref = P.tm.geometry.x0, band.g_ref
    log = StepLog(MOVING_NAMES[:12] + ("newton_it",), n_steps, h, snap, progress)
    u = initial_unknowns(P, initial, V_th, Rth, R_c, i0)
    x = P.tm.geometry.x
    uk = ch.start(u, 0.0, np.zeros(u.size), (x0 + x) / g_ref, R_c + Rth(0.0))
    st = dict(uk=uk, uk_prev=uk, x=x, v=0.0, fm=ch.force(uk, (x0 + x) / g_ref), whole=u, whole_prev=u, d=[])
    res_hist: list = []
    kinds: list = []
    its: list = []
    with log.guard(), single_thread_blas():
        A0 = _full(P, u)
        W0 = BandNewton(P, band, R_c).energy(A0, (x0 + x) / g_ref)
        psi = ch.psi(uk)
        row0 = [uk[-1], V_th(0.0) - Rth(0.0) * uk[-1], psi, psi / P.N, st["fm"], 0.0, W0]
        log.record(0, row0 + [R_c * uk[-1] ** 2, x, 0.0, F_ex(0.0), 0.0, 0], lambda: (0.0, A0, 0 * A0, x))
        for n in range(n_steps):
            t = (n + 1) * h
            Vt, Rt, Fx = V_th(t), Rth(t), F_ex(t)
            alpha, w1, w2 = bdf_coefficients(scheme == "euler" or n == 0 or _jump(n, t, h, V_th, Rth), h)
            # a snapshot at n+1, n+2 or n+3 needs the whole u_{n+1} (BDF2 history)
            need = any(log.snapshot_due(m) for m in (n + 1, n + 2, n + 3) if m <= n_steps)
            Fm = F_ex(t - 0.5 * h)  # the mechanics' load at the step's midpoint (as fem.dynamics)
            o = _chord_step(ch, st, alpha, w1, w2, Vt, R_c + Rt, t <= hold, Fm, h, mass, passes, need, pred)
            res_hist.append(o["rh"])
            kinds.append(o["kinds"])
            its.append(o["its"])
            if log.snapshot_due(n + 1):
                hf = w1 * st["whole"] + (w2 * st["whole_prev"] if w2 else 0.0)
                snapshot = (t, _full(P, o["whole"]), _full(P, alpha * o["whole"] - hf), o["x"])
            st = dict(
                uk=o["uk"],
                uk_prev=st["uk"],
                x=o["x"],
                v=o["v"],
                fm=o["fm"],
                whole=o["whole"],
                whole_prev=st["whole"],
                d=[ch.last_defect()] + st["d"][:EXTRAPOLATION_ORDER],
            )
            uk, i = o["uk"], o["uk"][-1]
            psi = ch.psi(uk)
            W = ch.energy(uk, o["udk"], psi)
            row = [i, Vt - Rt * i, psi, psi / P.N, o["fm"], ch.eddy(o["udk"]), W, R_c * i * i]
            log.record(n + 1, row + [o["x"], o["v"], Fx, o["p_mech"], len(o["kinds"])], lambda: snapshot)  # noqa: B023
    res = log.result(
        ch.factorizations, 0, MovingBHResult, residuals=res_hist, kinds=kinds, step_iterations=its
    )
    res.newton_iterations = int(res.columns["newton_it"].sum())
    return res


def _full(P: Problem, u: np.ndarray) -> np.ndarray:
    """Nodal ``A`` (Wb/m) of the unknowns ``u`` (Dirichlet nodes 0)."""
    A = np.zeros(P.ndof)
    A[P.free] = u[: P.free.size]
    return A
