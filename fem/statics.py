"""Magnetostatics: flux linkage, inductance, co-energy and force at a fixed current.

Force two ways:

* virtual work: ``f_m = -dW_co/dg`` at constant current, by a central difference of
  the co-energy ``W_co = i psi - W`` over two meshes whose gap band differs by
  ``+-dg`` (same topology, only the band rows move);
* eggshell (a volume-averaged Maxwell stress): ``F = -k int_shell T . grad xi`` with
  ``xi`` = 1 on the armature, falling to 0 across the gap band and over a layer of air
  beside and below it (:func:`shell_function`), ``T = nu0 (B B - |B|^2 I / 2)``.

``f_m > 0`` is the attraction (the armature pulled towards the pole face).

Armature flux linkage ``psi_a = N phi_a`` (:func:`armature_flux_linkage`): ``phi_a`` is
the flux along the armature through its cross-section at the window's mid-line
``X_m = w_centre_half + w_window / 2``, ``k (A_z(X_m, top) - A_z(X_m, bottom))`` (the
flux between two points of a 2-D field is the difference of ``A_z``; ``k = 2 depth``
counts both halves, so with no leakage ``psi_a = psi``). It is the flux that has
crossed the gap under the centre pole and returns through the outer leg, the flux the
armature's eddy currents (along z, in the plate) encircle; the coil's leakage through
the window and around the outside is ``psi - psi_a``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import Problem
from .materials import MU0

__all__ = [
    "StaticResult",
    "solve_static",
    "eggshell_force",
    "eggshell_matrix",
    "shell_function",
    "armature_flux_linkage",
    "armature_cut",
    "NewtonError",
]


class NewtonError(ArithmeticError):
    """Newton's method did not converge."""


@dataclass
class StaticResult:
    """One magnetostatic solution.

    Attributes
    ----------
    i : float
        Coil current (A).
    A : ndarray
        Nodal A_z (Wb/m).
    psi : float
        Flux linkage (Wb).
    L : float
        Secant inductance psi / i (H).
    W : float
        Magnetic energy (J).
    W_co : float
        Co-energy ``i psi - W`` (J).
    f_egg : float
        Eggshell force on the armature (N, > 0 attraction).
    newton_iterations : int
    psi_a : float
        Armature flux linkage ``N phi_a`` (Wb), :func:`armature_flux_linkage`.
    """

    i: float
    A: np.ndarray
    psi: float
    L: float
    W: float
    W_co: float
    f_egg: float
    newton_iterations: int
    psi_a: float = float("nan")


def _solve_free(P: Problem, mat, rhs):
    from scipy.sparse.linalg import spsolve

    f = P.free
    x = np.zeros(P.ndof)
    x[f] = spsolve(mat[f][:, f].tocsc(), rhs[f])
    return x


def solve_static(P: Problem, i: float, tol: float = 1e-8, maxit: int = 40, A0=None) -> StaticResult:
    """Solve ``K(A) A = c i`` (Newton for a nonlinear material).

    Parameters
    ----------
    P : Problem
    i : float
        Coil current (A).
    tol : float
        Relative residual at which Newton stops (-).
    maxit : int
        Newton iterations allowed.
    A0 : ndarray, optional
        Start of Newton (default: the solution with the initial permeabilities).

    Returns
    -------
    StaticResult

    Raises
    ------
    NewtonError
    """
    rhs = P.c * i
    A = _solve_free(P, P.stiffness(A0), rhs) if A0 is None or not P.nonlinear else A0.copy()
    it = 0
    if P.nonlinear:
        f = P.free
        r0 = np.linalg.norm(rhs[f]) + 1e-300
        for it in range(1, maxit + 1):  # noqa: B007  (the count is returned below)
            r = P.stiffness(A) @ A - rhs
            if np.linalg.norm(r[f]) <= tol * r0:
                break
            A = A - _solve_free(P, P.tangent(A), r)
        else:
            raise NewtonError(f"static Newton did not converge in {maxit} iterations at i = {i} A")
    psi = P.psi(A)
    W = P.energy(A)
    L = psi / i if i else float("nan")
    return StaticResult(i, A, psi, L, W, i * psi - W, eggshell_force(P, A), it, armature_flux_linkage(P, A))


def armature_cut(P: Problem) -> tuple[float, float, float]:
    """The cut of :func:`armature_flux_linkage`: ``(X_m, y_bottom, y_top)`` (m).

    ``X_m`` is the window's mid-line, ``y_bottom``, ``y_top`` the armature's faces.

    Parameters
    ----------
    P : Problem
    """
    g = P.tm.geometry
    arm = g.armature
    return g.w_centre_half + g.w_window / 2, arm.y0, arm.y1


def armature_flux_linkage(P: Problem, A) -> float:
    """Coil's linkage of the armature flux, ``N phi_a`` (Wb).

    ``phi_a = k (A_z(X_m, y_top) - A_z(X_m, y_bottom))`` at the cut of
    :func:`armature_cut`: the flux along the armature at the window's mid-line. The
    tensor mesh has grid lines on both armature faces, so ``A_z`` there is the
    interpolant's own (linear between the nodes of the face).

    Parameters
    ----------
    P : Problem
    A : ndarray
        Nodal A_z (Wb/m).
    """
    X, Y = P.tm.mesh.p
    xm, y0, y1 = armature_cut(P)
    tol = 1e-9 * max(float(np.ptp(Y)), 1e-300)

    def face(y):
        on = np.flatnonzero(np.abs(Y - y) <= tol)
        order = on[np.argsort(X[on])]
        return float(np.interp(xm, X[order], np.asarray(A)[order]))

    return float(P.N * P.k * (face(y1) - face(y0)))


def shell_function(P: Problem, width: float | None = None) -> np.ndarray:
    """Nodal eggshell function: 1 on the armature, 0 on the core and far air.

    Parameters
    ----------
    P : Problem
    width : float, optional
        Thickness of the shell beside and below the armature (m).

    Notes
    -----
    Above the armature it falls linearly across the gap band (to 0 at the pole face);
    beside and below it falls linearly over ``width`` (default: the armature thickness
    or half the air margin, whichever is smaller). Its support outside the armature is
    air only.
    """
    g = P.tm.geometry
    arm = g.armature
    d = width or min(g.armature_thickness, g.air_margin / 2)
    X, Y = P.tm.mesh.p
    fx = np.clip(1 - (X - arm.x1) / d, 0, 1)
    fy = np.where(
        Y > arm.y1,
        np.clip(1 - (Y - arm.y1) / g.gap, 0, 1),
        np.where(Y < arm.y0, np.clip(1 - (arm.y0 - Y) / d, 0, 1), 1.0),
    )
    return fx * fy


def eggshell_matrix(P: Problem, width: float | None = None):
    """Sparse symmetric ``Q`` with ``eggshell_force(P, A) == A @ Q @ A`` (N per (Wb/m)^2).

    The Maxwell stress is quadratic in grad A, so the eggshell force is a quadratic form;
    assembling it once makes the force of every time step one sparse product.

    Parameters
    ----------
    P : Problem
    width : float, optional
        Shell thickness (m), see :func:`shell_function`.
    """
    from skfem import BilinearForm, asm

    xi = P.basis.interpolate(shell_function(P, width))
    nu0 = 1 / MU0

    @BilinearForm
    def q(u, v, w):
        gx, gy = w["xi"].grad
        ux, uy = u.grad
        vx, vy = v.grad
        # -(T_yx xi_x + T_yy xi_y) with T_yx = -nu0 A_x A_y, T_yy = nu0 (A_x^2 - A_y^2) / 2
        return -nu0 * (-0.5 * (ux * vy + uy * vx) * gx + 0.5 * (ux * vx - uy * vy) * gy)

    return (P.k * asm(q, P.basis, xi=xi)).tocsr()


def eggshell_force(P: Problem, A, width: float | None = None) -> float:
    """Attraction on the armature by the eggshell Maxwell-stress integral (N).

    Parameters
    ----------
    P : Problem
    A : ndarray
        Nodal A_z (Wb/m).
    width : float, optional
        Shell thickness (m), see :func:`shell_function`.
    """
    from skfem import Functional, asm

    xi = shell_function(P, width)
    b = P.basis.interpolate(A).grad
    Bx, By = b[1], -b[0]
    gx = P.basis.interpolate(xi).grad
    nu0 = 1 / MU0
    # force on the armature in +Y: F_y = -int (T_yx dxi/dx + T_yy dxi/dy)
    Tyx = nu0 * By * Bx
    Tyy = nu0 * 0.5 * (By**2 - Bx**2)
    dens = -(Tyx * gx[0] + Tyy * gx[1])
    return float(P.k * asm(Functional(lambda w: w["d"]), P.basis, d=dens))
