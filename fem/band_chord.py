"""Field-circuit step of the moving B-H problem: Newton with a frozen tangent on the band.

The step's equations at the gap ratio ``s`` (:mod:`fem.dynamics_bh`) are

    F(u) = J0(s) u + d(u) - b = 0,    d(u) = N(u) - T0 u,

with ``N(u) = K_iron(A) A`` the B-H regions' load (:class:`fem.iron.IronPart`), ``T0``
its tangent at an earlier iterate ``u*`` and ``J0(s) = alpha Mx + K_lin + s K_xx +
K_yy / s + T0 + circuit(R)`` (``K_lin``: the linear regions outside the gap band). The
iteration is

    u_{k+1} = J0(s)^-1 (b - d(u_k)),       i.e. u_{k+1} = u_k - J0(s)^-1 F(u_k),

solved by :class:`fem.motion.BandSolver` (one sparse LU of ``J0``'s gap-independent
part, a small dense Schur complement per gap): a Newton step when ``T0`` is the tangent
at ``u_k`` (refactorised there), a chord step otherwise. Its residual is
``F(u_{k+1}) = d(u_{k+1}) - d(u_k)``: it lives on the B-H regions' nodes, so an
iteration recovers only the unknowns the B-H load and the outputs need (the B-H
regions, the conductors, the coil, the force shell and the current), never the whole
field.

Refactorisation rule: ``T0`` is re-taken at the current iterate (a new
:class:`~fem.motion.BandSolver`: one sparse LU) when an iteration shrinks the residual
by less than the factor ``ratio`` (:data:`CHORD_RATIO` = 0.3; the next iteration is then
a true Newton step, and Newton steps follow while they contract less than that), when
the scheme coefficient or the source resistance changes, and at the first solve; a
chord iterate that grows the residual is undone first. ``ratio = 0`` is Newton's method
(a tangent per iteration); near the solution a chord iteration contracts linearly, at
the rate ``|J0^-1 (J - J0)|`` (measured 1e-6 - 0.2 on the lock, growing with the age
of the tangent).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .assembly import Problem
from .iron import IronPart
from .motion import BandSolver, GapBand, _MatVec, single_thread_blas

__all__ = ["BandChord", "CHORD_RATIO"]

#: an iteration with the frozen tangent must shrink the residual at least this much (-)
CHORD_RATIO = 0.3


class BandChord:
    """Frozen-tangent Newton (chord, refactorised by :data:`CHORD_RATIO`) on the band.

    Parameters
    ----------
    P : Problem
        B-H materials, assembled at its geometry's opening (the band's reference gap).
    band : GapBand
        The band of ``P`` (``nonlinear=True``).
    R_c : float
        Coil resistance (ohm).
    tol : float
        Relative residual ``|F| / |b|`` (-) at which the iteration stops.
    maxit : int
        Most iterations per solve.
    ratio : float
        Refactorisation threshold of the residual's contraction per iteration (-).
    """

    def __init__(self, P: Problem, band: GapBand, R_c: float, tol=1e-10, maxit=40, ratio=CHORD_RATIO):
        import scipy.sparse as sp

        self.P, self.band, self.R_c, self.tol, self.maxit, self.ratio = P, band, R_c, tol, maxit, ratio
        self.iron = IronPart(P)
        f = P.free
        self.f, self.nf = f, f.size
        nf = f.size
        n = nf + 1

        def ext(K):
            K = sp.csr_matrix(K)[f][:, f]
            K.resize((n, n))
            return K.tocsr()

        Mx = sp.bmat([[P.M[f][:, f], None], [sp.csr_matrix(P.k * P.c[f][None, :]), None]], format="csr")
        Mx.resize((n, n))
        self.Mx = Mx
        self.K1, self.K2 = ext(band.Kxx), ext(band.Kyy)
        self.Klin = ext(band.K_fixed - self.iron.stiffness())  # linear regions off the band
        coup = sp.lil_matrix((n, n))
        coup[:nf, nf] = -P.c[f][:, None]
        self.coup = coup.tocsr()
        self.bu = band.unknowns(P)
        pos = -np.ones(P.ndof, dtype=int)
        pos[f] = np.arange(nf)
        Qf, Qy = ext(band.Q_fixed), ext(band.Qyy)
        sup = [Mx.tocoo().col, pos[self.iron.nodes], Qf.tocoo().col, Qy.tocoo().col, [nf]]
        keep = np.unique(np.concatenate([np.asarray(a, dtype=int) for a in sup]))
        self.keep = keep[keep >= 0]
        self.kf = self.keep[:-1]  # the kept field unknowns (the last kept one is i)
        self.nodes_k = f[self.kf]  # their nodes
        self.Mx_k = _MatVec(Mx[:, self.keep])  # Mx's columns lie in keep
        self.M_kk = _MatVec(P.M[self.nodes_k][:, self.nodes_k])
        self.c_k = P.c[self.nodes_k]
        qs = np.unique(np.r_[Qf.tocoo().col, Qy.tocoo().col])
        self.qidx = qs[qs < nf]  # the force shell's unknowns
        self.q_pos = np.searchsorted(self.keep, self.qidx)  # their places in keep
        self.Qf_q, self.Qy_q = _MatVec(Qf[self.qidx][:, self.qidx]), _MatVec(Qy[self.qidx][:, self.qidx])
        self.K1b, self.K2b = _MatVec(self.K1[:, self.bu]), _MatVec(self.K2[:, self.bu])
        self._A = np.zeros(P.ndof)
        self._S: Any = None  # (key, BandSolver, T0 on the kept unknowns)
        self._prep: Any = None  # the last prepared right-hand side (see _prepared)
        self._iron_at: tuple | None = None  # (uk, b2, nu) of the last B-H load
        self._t_at: Any = None
        self._last: dict | None = None
        self.factorizations = 0  # tangents taken (BandSolver builds: one sparse LU each)

    # ---- unknowns ----------------------------------------------------------------------
    def field(self, uk: np.ndarray) -> np.ndarray:
        """Nodal ``A`` (Wb/m) with the kept unknowns ``uk`` set (other nodes: 0).

        Parameters
        ----------
        uk : ndarray
            The kept unknowns (positions :attr:`keep` of ``(A_free, i)``).
        """
        self._A[self.nodes_k] = uk[:-1]
        return self._A

    def start(self, u: np.ndarray, alpha: float, b: np.ndarray, s: float, R: float) -> np.ndarray:
        """Take the whole unknowns ``u`` as the last solution (its residual evaluated at
        ``(alpha, b, s, R)``); returns its kept unknowns.

        Parameters
        ----------
        u : ndarray
            Unknowns ``(A_free, i)`` (Wb/m, A).
        alpha : float
            Leading coefficient of the time scheme (1/s).
        b : ndarray
            Right-hand side (history terms and the drive voltage).
        s : float
            Gap ratio (-): the gap over the band's reference gap.
        R : float
            Resistance of the circuit loop (ohm).
        """
        r = self.residual(u, alpha, b, s, R)
        uk = u[self.keep].copy()
        self._last = dict(
            uk=uk, uB=u[self.bu].copy(), r=r, alpha=alpha, b=b.copy(), s=s, R=R, whole=u.copy(), d=None
        )
        return self._last["uk"]

    def residual(self, u, alpha, b, s, R) -> np.ndarray:
        """``F(u) = alpha Mx u + G(u, s) - b`` of the whole unknowns (for :meth:`start`
        and checks; the iteration itself never forms it).

        Parameters
        ----------
        u : ndarray
            Unknowns ``(A_free, i)`` (Wb/m, A).
        alpha : float
            Leading coefficient of the time scheme (1/s).
        b : ndarray
            Right-hand side.
        s : float
            Gap ratio (-).
        R : float
            Resistance of the circuit loop (ohm).
        """
        A = np.zeros(self.P.ndof)
        A[self.f] = u[: self.nf]
        r = alpha * (self.Mx @ u) - b + (self.Klin + s * self.K1 + self.K2 / s + self.coup) @ u
        r[: self.nf] += self.iron.load(A)[self.f]
        r[-1] += R * u[-1]
        return r

    # ---- the frozen tangent ------------------------------------------------------------------
    def _tangent(self, key, uk: np.ndarray) -> None:
        """A new :class:`~fem.motion.BandSolver` of ``J0`` with ``T0`` at ``uk``."""
        import scipy.sparse as sp

        alpha, R = key
        f, n = self.f, self.nf + 1
        T0 = sp.csr_matrix(self.iron.tangent(self.field(uk))[f][:, f])
        T0.resize((n, n))
        Rm = sp.csr_matrix(([R], ([self.nf], [self.nf])), shape=(n, n))
        # one BLAS thread: the dense set-up (S_OO^-1 S_OB, the SVDs of the recovery rows)
        # is small, and threads on a loaded machine make it 10-50 times slower
        with single_thread_blas():
            S = BandSolver(
                (alpha * self.Mx + self.Klin + T0 + self.coup + Rm).tocsr(), self.K1, self.K2, self.bu
            )
            S.rows(self.keep)  # set-up work of the recoveries, not per iteration
            S.rows(self.qidx)
        self._S = (key, S, _MatVec(T0[self.keep][:, self.keep]))
        self._t_at = uk  # the iterate of the tangent (an iteration from it is Newton's)
        self.factorizations += 1

    def _defect(self, uk: np.ndarray) -> np.ndarray:
        """``d(u) = N(u) - T0 u`` (all rows; nonzero on the kept ones only)."""
        d = np.zeros(self.nf + 1)
        d[self.keep] = -(self._S[2] @ uk)
        N, b2, nu = self.iron.evaluate(self.field(uk))
        d[self.kf] += N[self.nodes_k]
        self._iron_at = (uk, b2, nu)
        return d

    # ---- the solve -------------------------------------------------------------------------
    def _initial_residual(self, alpha, b, s, R) -> np.ndarray:
        """``F`` of the last solution at the new ``(alpha, b, s, R)``: its residual
        there plus the change of the linear terms (on the kept and band unknowns)."""
        L = self._last
        assert L is not None
        r = L["r"] - (b - L["b"])
        if alpha != L["alpha"]:
            r += (alpha - L["alpha"]) * (self.Mx_k @ L["uk"])
        if s != L["s"]:
            r += (s - L["s"]) * (self.K1b @ L["uB"]) + (1.0 / s - 1.0 / L["s"]) * (self.K2b @ L["uB"])
        r[-1] += (R - L["R"]) * L["uk"][-1]
        return r

    def _prepared(self, S: BandSolver, b: np.ndarray, d: np.ndarray):
        """``(y, rhs)`` of the right-hand side ``b - d`` (one sparse solve), reused for the
        same ``S``, ``b`` and ``d`` objects (the passes of a step share their first)."""
        c = self._prep
        if c is not None and c[0] is S and c[1] is b and c[2] is d:
            return c[3], c[4]
        rhs = b - d
        y = S.prepare(rhs)
        self._prep = (S, b, d, y, rhs)
        return y, rhs

    def _start_defect(self, key, d_start):
        """The defect of the first iteration: ``d_start`` when it belongs to the current
        tangent, else that of the last solution (the tangent taken first if ``key``,
        the scheme coefficient and resistance, changed)."""
        L = self._last
        assert L is not None
        fresh = False
        if self._S is None or self._S[0] != key:
            self._tangent(key, L["uk"])
            fresh = True
        if d_start is not None and d_start[0] == self.factorizations:
            return d_start, fresh
        if L["d"] is None or L["d"][0] != self.factorizations:
            L["d"] = (self.factorizations, self._defect(L["uk"]))
        return L["d"], fresh

    def last_defect(self) -> tuple:
        """``(tangent number, d(u))`` of the last solution (``None`` before the first
        iteration): the caller's history for :meth:`solve`'s ``d_start``."""
        assert self._last is not None
        return self._last["d"]

    def predict(self, alpha: float, b: np.ndarray, s: float, R: float, d_start=None) -> tuple[float, int]:
        """``(force (N), iterations)`` after one chord iteration at ``(alpha, b, s, R)``
        (no residual check: the predictor pass of a step, whose force only estimates the
        mean force of the step); the last solution's force and no iteration if its
        residual is already below ``tol``.

        Parameters
        ----------
        alpha : float
            Leading coefficient of the time scheme (1/s).
        b : ndarray
            Right-hand side (history terms and the drive voltage).
        s : float
            Gap ratio (-): the gap over the band's reference gap.
        R : float
            Resistance of the circuit loop (ohm).
        d_start : tuple, optional
            ``(tangent number, defect)`` for the iteration's right-hand side ``b - d``
            (e.g. extrapolated in time from :meth:`last_defect` of the steps before).
        """
        L = self._last
        assert L is not None
        r = self._initial_residual(alpha, b, s, R)
        if np.linalg.norm(r) <= self.tol * (np.linalg.norm(b) + 1e-300):
            return self.force(L["uk"], s), 0
        d, _ = self._start_defect((round(alpha, 12), R), d_start)
        S = self._S[1]
        y, rhs = self._prepared(S, b, d[1])
        return self.force_q(S.recover(y, S.band_solution(s, rhs, y), self.qidx), s), 1

    def solve(
        self,
        alpha: float,
        b: np.ndarray,
        s: float,
        R: float,
        d_start=None,
        min_iterations=0,
        max_iterations=None,
    ):
        """Iterate to ``F(u) = 0`` at ``(alpha, b, s, R)`` from the last solution.

        Returns ``(uk, hist, kinds)``: the kept unknowns, the relative residuals
        ``|F| / |b|`` (-; the first: of the last solution, before any iteration) and per
        iteration ``"N"`` (Newton: the tangent taken at that iterate) or ``"c"`` (chord);
        :meth:`whole` gives all unknowns.

        Parameters
        ----------
        alpha : float
            Leading coefficient of the time scheme (1/s).
        b : ndarray
            Right-hand side (history terms and the drive voltage).
        s : float
            Gap ratio (-): the gap over the band's reference gap.
        R : float
            Resistance of the circuit loop (ohm).
        d_start : tuple, optional
            ``(tangent number, defect)`` for the first iteration's right-hand side
            (extrapolated in time; used while that tangent is the current one): the
            first iterate is then ``J0^-1 (b - d_start)`` instead of a chord step from the
            last solution, and its residual is still ``d(u_1) - d_start``.
        min_iterations : int
            Iterate at least this often even from a start below the tolerance (a start
            from a nearby solution, e.g. the predictor's, would otherwise be kept with
            its residual just below the tolerance, a bias that accumulates over steps).
        max_iterations : int, optional
            Stop after this many iterations, converged or not (a probe: the last
            residual tells).

        Raises
        ------
        ArithmeticError
            If the residual does not fall below ``tol`` within ``maxit`` iterations.
        """
        L = self._last
        if L is None:
            raise RuntimeError("BandChord.solve before start()")
        scale = np.linalg.norm(b) + 1e-300
        r = self._initial_residual(alpha, b, s, R)
        rn = float(np.linalg.norm(r))
        uk, uB, hist, band = L["uk"], L["uB"], [rn / scale], L["whole"]
        kinds: list[str] = []
        key, dk = (round(alpha, 12), R), L["d"]
        if hist[-1] > self.tol or min_iterations > 0:
            d_use, fresh = self._start_defect(key, d_start)
            dk = L["d"]  # the last solution's defect (taken by _start_defect if needed)
        while hist[-1] > self.tol or len(kinds) < min_iterations:
            if max_iterations is not None and len(kinds) >= max_iterations:
                break
            if len(kinds) >= self.maxit:
                raise ArithmeticError(f"Newton did not converge at gap ratio {s:g} (residuals {hist[-3:]})")
            if d_use is None:
                if dk is None or dk[0] != self.factorizations:
                    dk = (self.factorizations, self._defect(uk))
                d_use = dk
            S = self._S[1]
            y, rhs = self._prepared(S, b, d_use[1])
            uB_new = S.band_solution(s, rhs, y)
            uk_new = S.recover(y, uB_new, self.keep)
            d_new = self._defect(uk_new)
            r_new = d_new - d_use[1]  # F(u_new) = J0 u_new + d(u_new) - b
            rn_new = float(np.linalg.norm(r_new))
            guess = d_use is not dk  # from the extrapolated defect, not from uk
            # a chord iterate that grew the residual is undone (but at the tolerance)
            if fresh or rn_new < rn or hist[-1] <= self.tol:
                kinds.append("N" if self._t_at is uk and not guess else "c")
                uk, uB, r, band = uk_new, uB_new, r_new, (S, y, uB_new)
                dk = (self.factorizations, d_new)
                slow, rn = rn_new > self.ratio * rn, rn_new
                hist.append(rn / scale)
            else:
                slow = not guess
            d_use = None
            # the rule judges iterations from the last iterate only (a start from the
            # extrapolated defect that did worse is just undone)
            fresh = slow and not guess and hist[-1] > self.tol
            if fresh:
                # the iteration contracted too little: take the tangent at the current
                # iterate, the next iteration is a Newton step
                self._tangent(key, uk)
        self._last = dict(uk=uk, uB=uB, r=r, alpha=alpha, b=b, s=s, R=R, whole=band, d=dk)
        return uk, hist, kinds

    def whole(self) -> np.ndarray:
        """All unknowns ``(A_free, i)`` of the last solution (recovered from the band
        solution: a dense product with all of ``S_OO^-1 S_OB``, for snapshots)."""
        assert self._last is not None
        w = self._last["whole"]
        if isinstance(w, tuple):
            S, y, uB = w
            w = self._last["whole"] = S.recover(y, uB)
        return w

    # ---- outputs ---------------------------------------------------------------------------
    def force(self, uk: np.ndarray, s: float) -> float:
        """Eggshell force (N) of the kept unknowns at the gap ratio ``s``.

        Parameters
        ----------
        uk : ndarray
            Kept unknowns.
        s : float
            Gap ratio (-).
        """
        return self.force_q(uk[self.q_pos], s)

    def force_q(self, aq: np.ndarray, s: float) -> float:
        """Eggshell force (N) of the shell's unknowns ``aq`` (positions :attr:`qidx`).

        Parameters
        ----------
        aq : ndarray
            ``A`` (Wb/m) at the force shell's unknowns.
        s : float
            Gap ratio (-).
        """
        return float(aq @ (self.Qf_q @ aq) + (aq @ (self.Qy_q @ aq)) / s**2)

    def psi(self, uk: np.ndarray) -> float:
        """Flux linkage of the coil (Wb) of the kept unknowns.

        Parameters
        ----------
        uk : ndarray
            Kept unknowns.
        """
        return float(self.P.k * self.c_k @ uk[:-1])

    def energy(self, uk: np.ndarray, udk: np.ndarray, psi: float) -> float:
        """Magnetic energy of the full model (J) of a solved step from its field
        equation: ``k A.K_lin A = i psi - k A.M dA/dt - k int nu |B|^2`` (iron), plus
        ``k int w(B)`` of the iron.

        Parameters
        ----------
        uk, udk : ndarray
            Kept unknowns and their time derivative (the scheme's).
        psi : float
            Flux linkage (Wb).
        """
        k = self.P.k
        at = self._iron_at[1:] if self._iron_at is not None and self._iron_at[0] is uk else None
        w, work = self.iron.energy_and_work(self.field(uk), at)
        a = uk[:-1]
        return 0.5 * (uk[-1] * psi - k * float(a @ (self.M_kk @ udk[:-1])) - k * work) + k * w

    def eddy(self, udk: np.ndarray) -> float:
        """Eddy-current loss (W) of the kept time derivative.

        Parameters
        ----------
        udk : ndarray
            Time derivative of the kept unknowns.
        """
        a = udk[:-1]
        return float(self.P.k * a @ (self.M_kk @ a))
