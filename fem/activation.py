"""Activation circuits on the FEM coil, armature fixed: direct, capacitor, supplementary
inductor (flux or energy junction), as the lumped model (``cosim.lumped.reference``).

Unknowns ``u = (A_free, i, v_C)``; per circuit mode the system is

    M_ff dA/dt + K_ff A - c i                   = 0
    k c . dA/dt + L_x di/dt + (R_c + R_x) i + a_C v_C = V_x
    C dv_C/dt - a_C i                            = 0

with the mode's Thevenin source ``V_x``, resistance ``R_x``, series inductance ``L_x``
and ``a_C`` = 1 only while the capacitor is in the loop (elsewhere ``v_C`` is frozen):

* stand-by: ``V_sup`` through ``Z_x``;
* direct: ``V_up`` through ``R_on``;
* capacitor: ``V_up - v_C`` through ``R_on``, ``v_C = V_C0`` at activation,
  ``dv_C/dt = i / C`` (the lumped model's convention);
* inductor: ``V_sup`` through ``R_on + R_s`` with ``L_s`` in series; at activation
  the coil current jumps to the common current ``i_a`` of the junction: ``"flux"``
  ``psi + L_s i_2 = psi' + L_s i_a`` or ``"energy"`` ``W + L_s i_2^2/2 = W' + L_s
  i_a^2/2`` (thesis 5.65-5.68), with the field in the conductors frozen across the jump
  (as the lumped eddy fluxes) and the non-conducting field following ``i_a``.

Activation starts at the first grid time at or after ``t_activate``; BDF2 restarts with
one implicit-Euler step there (the current jumps at an inductor junction). One LU per
mode and scheme coefficient. No restoration: the run stays in the activation mode.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

import numpy as np

from .assembly import Problem
from .statics import eggshell_matrix
from .timeloop import StepLog, TransientResult
from .transient import initial_unknowns

__all__ = ["Circuit", "ActivationResult", "run_activation", "junction"]

KINDS = ("none", "direct", "capacitor", "inductor")


@dataclass(frozen=True)
class Circuit:
    """Drive of the coil (V, ohm, F, H, A; keys of the scenario's ``[circuit]``).

    Parameters
    ----------
    V_sup : float
        Stand-by supply voltage, V.
    Z_x : float
        Stand-by series resistance, ohm.
    activation : str
        Activation circuit: ``"none"``, ``"direct"``, ``"capacitor"`` or ``"inductor"``.
    t_activate : float
        Time of activation, s (negative: never).
    V_up : float
        Activation voltage of the direct and capacitor circuits, V.
    R_on : float
        Resistance of the activation switch, ohm.
    C : float
        Capacitance of the capacitor circuit, F.
    V_C0 : float
        Capacitor voltage at activation, V.
    L_s : float
        Supplementary inductance of the inductor circuit, H.
    i_2 : float
        Current of the supplementary inductor before the junction, A.
    R_s : float
        Resistance of the supplementary inductor, ohm.
    junction : str
        Rule of the inductor junction: ``"flux"`` or ``"energy"``.
    """

    V_sup: float = 12.0
    Z_x: float = 500.0
    activation: str = "none"
    t_activate: float = -1.0
    V_up: float = 95.0
    R_on: float = 0.0
    C: float = 500e-6
    V_C0: float = 0.0
    L_s: float = 0.1
    i_2: float = 0.5
    R_s: float = 0.0
    junction: str = "flux"

    def __post_init__(self):
        if self.activation not in KINDS:
            raise ValueError(f"activation {self.activation!r}: expected one of {KINDS}")
        if self.junction not in ("flux", "energy"):
            raise ValueError(f"junction {self.junction!r}: expected 'flux' or 'energy'")

    def mode(self, active: bool) -> tuple:
        """``(V_x, R_x, L_x, a_C, V_source)`` of stand-by or the activation.

        Parameters
        ----------
        active : bool
            True for the activation mode, False for stand-by.

        Returns
        -------
        tuple
            Thevenin source ``V_x`` (V), resistance ``R_x`` (ohm), series inductance
            ``L_x`` (H), capacitor flag ``a_C`` (1 in the loop, else 0) and the supply
            voltage ``V_source`` (V).
        """
        a = self.activation if active else "none"
        if a == "direct":
            return self.V_up, self.R_on, 0.0, 0.0, self.V_up
        if a == "capacitor":
            return self.V_up, self.R_on, 0.0, 1.0, self.V_up
        if a == "inductor":
            return self.V_sup, self.R_on + self.R_s, self.L_s, 0.0, self.V_sup
        return self.V_sup, self.Z_x, 0.0, 0.0, self.V_sup


@dataclass
class ActivationResult(TransientResult):
    """:class:`~fem.transient.TransientResult` with ``v_C``, ``P_supply``, ``P_ext``
    (loss in the external resistors) columns, the junction's ``spark`` loss (J), the
    time of activation ``t_act`` (s) and the circuit.

    Parameters
    ----------
    time : ndarray
        Record times, s.
    columns : dict
        ``{name: ndarray}`` of the recorded quantities (those of
        :class:`~fem.transient.TransientResult` plus ``v_C`` (V), ``P_supply`` and
        ``P_ext`` (W)).
    snapshots : dict
        ``{step: (t, A, dA/dt)}`` of the kept fields.
    factorizations : int
        Sparse factorisations of the run.
    newton_iterations : int
        Newton iterations of the run (B-H materials).
    interrupted : bool
        True when the run stopped early (Ctrl-C) and the records end there.
    spark : float
        Energy lost at the inductor junction, J.
    t_act : float
        Time of activation, s (NaN when there was none).
    circuit : Circuit or None
        The drive of the run.
    """

    spark: float = 0.0
    t_act: float = math.nan
    circuit: Circuit | None = None

    def books(self) -> dict:
        """Energies (J) from the supply: ohmic (coil and external), eddy, change of
        magnetic energy, work on a moving armature (``E_mech``), change of capacitor and
        supplementary-inductor energy, the junction's loss, the coil-terminal ``E_in``
        (not booked), and
        ``rel_mismatch`` (supply minus the rest, over the supply)."""
        c, h = self.columns, np.diff(self.time)
        E = {
            k: float(np.sum(h * c[col][1:]))
            for k, col in (
                ("E_supply", "P_supply"),
                ("E_ohm", "P_ohm"),
                ("E_ext", "P_ext"),
                ("E_eddy", "P_eddy"),
            )
        }
        E["dW_mag"] = float(c["W_mag"][-1] - c["W_mag"][0])
        # at the coil's terminals (not in the books: it misses the junction's jump)
        E["E_in"] = float(np.sum(h * (c["V_sens"] * c["i"])[1:]))
        # a moving armature (fem.dynamics.run_moving): the work of the magnetic force
        E["E_mech"] = float(np.sum(h * c["P_mech"][1:])) if "P_mech" in c else 0.0
        cc = self.circuit
        assert cc is not None  # run_activation and run_moving record their circuit
        act = np.isfinite(self.t_act)
        E["dE_C"] = (
            0.5 * cc.C * (c["v_C"][-1] ** 2 - cc.V_C0**2) if act and cc.activation == "capacitor" else 0.0
        )
        E["dE_Ls"] = (
            0.5 * cc.L_s * (c["i"][-1] ** 2 - cc.i_2**2) if act and cc.activation == "inductor" else 0.0
        )
        E["spark"] = self.spark
        rest = sum(E[k] for k in ("E_ohm", "E_ext", "E_eddy", "dW_mag", "E_mech", "dE_C", "dE_Ls", "spark"))
        E["rel_mismatch"] = (E["E_supply"] - rest) / abs(E["E_supply"])
        return E

    def energy_balance(self) -> dict:
        """The books of :meth:`books` (from the supply: the coil-terminal energy of
        :meth:`TransientResult.energy_balance` misses the inductor junction's jump)."""
        return self.books()


def junction(P: Problem, A: np.ndarray, L_s: float, i_2: float, rule: str, K=None):
    """Field ``A'`` and common current ``i_a`` (A) after joining ``L_s`` carrying ``i_2``.

    The nodal ``A`` of the conductors (and the Dirichlet nodes) is kept; the rest solves
    statics with the coil current ``i_a``, so ``A' = A0 + i_a A1``.

    Parameters
    ----------
    P : Problem
        Linear materials.
    A : ndarray
        Nodal field before the junction (Wb/m).
    L_s, i_2 : float
        Supplementary inductance (H) and its current (A).
    rule : {"flux", "energy"}
    K : sparse matrix, optional
        Stiffness of the present geometry (a moving armature's gap,
        :meth:`fem.motion.GapBand.K`); default ``P.stiffness()``.

    Returns
    -------
    A_new : ndarray
    i_a : float
    spark : float
        Energy lost at the junction (J): 0 for the energy rule.
    """
    from scipy.sparse.linalg import splu

    K = P.stiffness() if K is None else K.tocsr()
    cond = np.zeros(P.ndof, bool)
    cond[np.unique(P.M.tocoo().row)] = True
    nc = np.setdiff1d(P.free, np.nonzero(cond)[0])
    lu = splu(K[nc][:, nc].tocsc())
    A0 = A.copy()
    A0[nc] = lu.solve(-(K[nc] @ np.where(np.isin(np.arange(P.ndof), nc), 0.0, A)))
    A1 = np.zeros(P.ndof)
    A1[nc] = lu.solve(P.c[nc])
    k = P.k
    W = lambda a, b: 0.5 * k * float(a @ (K @ b))  # noqa: E731
    psi_b, W_b = P.psi(A), W(A, A)
    psi0, psi1 = P.psi(A0), P.psi(A1)
    if rule == "flux":
        i_a = (psi_b + L_s * i_2 - psi0) / (psi1 + L_s)
    else:
        # W(i) + L_s i^2 / 2 = W_b + L_s i_2^2 / 2, W(i) = W00 + 2 W01 i + W11 i^2
        a2, a1 = W(A1, A1) + 0.5 * L_s, 2 * W(A0, A1)
        a0 = W(A0, A0) - W_b - 0.5 * L_s * i_2**2
        i_a = (-a1 + math.sqrt(a1 * a1 - 4 * a2 * a0)) / (2 * a2)
    A_new = A0 + i_a * A1
    spark = W_b + 0.5 * L_s * i_2**2 - W(A_new, A_new) - 0.5 * L_s * i_a**2
    return A_new, float(i_a), float(spark)


def _system(P: Problem, R_c: float, mode: tuple, C: float):
    """``(Mx, Kx)`` of one circuit mode (sparse, unknowns ``A_free, i, v_C``)."""
    import scipy.sparse as sp

    f = P.free
    nf = f.size
    _, R, L, aC, _ = mode
    c = P.c[f][:, None]
    Mx = sp.bmat(
        [
            [P.M[f][:, f], None, None],
            [sp.csr_matrix(P.k * c.T), sp.csr_matrix([[L]]), None],
            [None, None, sp.csr_matrix([[C]])],
        ],
        format="csr",
    )
    Kx = sp.bmat(
        [
            [P.stiffness()[f][:, f], sp.csr_matrix(-c), None],
            [None, sp.csr_matrix([[R_c + R]]), sp.csr_matrix([[aC]])],
            [None, sp.csr_matrix([[-aC]]), sp.csr_matrix((1, 1))],
        ],
        format="csr",
    )
    assert Mx.shape == Kx.shape == (nf + 2, nf + 2)
    return Mx, Kx


def run_activation(
    P: Problem,
    R_c: float,
    circuit: Circuit,
    h: float,
    n_steps: int,
    scheme: str = "bdf2",
    initial: str = "standby",
    snapshot_every: int = 0,
    progress: Callable[[float], None] | None = None,
) -> ActivationResult:
    """Step the fixed-armature lock through stand-by and ``circuit``'s activation.

    Parameters
    ----------
    P : Problem
        Linear materials, the armature at its geometry's opening.
    R_c : float
        Coil resistance (ohm).
    circuit : Circuit
    h : float
        Time step (s).
    n_steps : int
    scheme : {"bdf2", "euler"}
    initial : {"standby", "zero"}
    snapshot_every : int
        Keep the field ``(t, A, dA/dt)`` every so many steps (0: first and last only).
    progress : callable, optional
        Called with the fraction of steps done.

    Returns
    -------
    ActivationResult
        Columns ``i, V_sens, psi, phi, f_m, P_eddy, W_mag, P_ohm, v_C, P_supply, P_ext``;
        after a Ctrl-C the steps done, ``interrupted`` set.
    """
    from scipy.sparse.linalg import splu

    if P.nonlinear:
        raise ValueError("run_activation needs linear materials")
    f, nf, cc = P.free, P.free.size, circuit
    modes = {a: cc.mode(a) for a in (False, True)}
    systems = {a: _system(P, R_c, modes[a], cc.C) for a in modes}
    lus: dict = {}
    u = np.zeros(nf + 2)
    u[: nf + 1] = initial_unknowns(P, initial, lambda t: cc.V_sup, lambda t: cc.Z_x, R_c)
    u[-1] = cc.V_C0
    out = _Outputs(P, R_c, modes)
    log = StepLog(out.NAMES, n_steps, h, snapshot_every, progress)
    log.record(0, out.row(u, np.zeros_like(u), False), lambda: out.snapshot(0.0, u, np.zeros_like(u)))
    active, t_act, spark, since, u_prev = False, math.nan, 0.0, 0, None
    with log.guard():
        for n in range(n_steps):
            t_n = n * h
            if cc.activation != "none" and not active and 0 <= cc.t_activate <= t_n + 1e-12 * h:
                active, t_act, since, u_prev = True, t_n, 0, None
                if cc.activation == "capacitor":
                    u = u.copy()
                    u[-1] = cc.V_C0
                elif cc.activation == "inductor":
                    A_new, i_a, spark = junction(P, out.full(u), cc.L_s, cc.i_2, cc.junction)
                    u = np.r_[A_new[f], i_a, u[-1]]
            Mx, Kx = systems[active]
            first = scheme == "euler" or since == 0
            alpha, w1, w2 = (1.0 / h, 1.0 / h, 0.0) if first else (1.5 / h, 2.0 / h, -0.5 / h)
            key = (active, first)
            if key not in lus:
                lus[key] = splu((alpha * Mx + Kx).tocsc())
            if w2:
                assert u_prev is not None  # BDF2 (w2 != 0) only once a step since activation exists
                hist = w1 * u + (w2 * u_prev)
            else:
                hist = w1 * u + 0.0
            b = Mx @ hist
            b[nf] += modes[active][0]
            u_new = lus[key].solve(b)
            u_prev, u = u, u_new
            since += 1
            ud, t1 = alpha * u - hist, (n + 1) * h
            log.record(n + 1, out.row(u, ud, active), partial(out.snapshot, t1, u, ud))
    return log.result(len(lus), 0, cls=ActivationResult, spark=spark, t_act=t_act, circuit=cc)


class _Outputs:
    """The recorded quantities of one step of :func:`run_activation` (SI units)."""

    NAMES = ("i", "V_sens", "psi", "phi", "f_m", "P_eddy", "W_mag", "P_ohm", "v_C", "P_supply", "P_ext")

    def __init__(self, P: Problem, R_c: float, modes: dict):
        self.P, self.R_c, self.modes = P, R_c, modes
        self.Q, self.K = eggshell_matrix(P), P.stiffness()
        self.A_full = np.zeros(P.ndof)

    def full(self, v: np.ndarray) -> np.ndarray:
        """The whole field (a copy) from the unknowns ``v``."""
        self.A_full[self.P.free] = v[: self.P.free.size]
        return self.A_full.copy()

    def row(self, u: np.ndarray, ud: np.ndarray, active: bool) -> dict:
        """The outputs for the unknowns ``u`` and their rate ``ud`` in mode ``active``."""
        P, R_c = self.P, self.R_c
        A, Ad, i = self.full(u), self.full(ud), u[P.free.size]
        _, R, _, _, Vs = self.modes[active]
        psi = P.psi(A)
        return {
            "i": i,
            "V_sens": R_c * i + P.k * float(P.c @ Ad),
            "psi": psi,
            "phi": psi / P.N,
            "f_m": float(A @ (self.Q @ A)),
            "P_eddy": P.eddy_power(Ad),
            "W_mag": 0.5 * P.k * float(A @ (self.K @ A)),
            "P_ohm": R_c * i * i,
            "v_C": u[-1],
            "P_supply": Vs * i,
            "P_ext": R * i * i,
        }

    def snapshot(self, t: float, u: np.ndarray, ud: np.ndarray) -> tuple:
        """The kept field ``(t, A, dA/dt)``."""
        return t, self.full(u), self.full(ud)
