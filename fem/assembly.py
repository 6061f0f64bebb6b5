"""Finite-element forms and the assembled A_z problem of the half model.

Weak form per unit depth (half model, ``A_z = 0`` on the symmetry line and the outer
boundary)::

    int sigma dA/dt v + int nu(|B|^2) grad A . grad v = i int_coil (N / S_coil) v

with ``B = (dA/dy, -dA/dx)``. Full-model quantities are half-model integrals times
``k = 2 * depth``: flux linkage ``psi = k c^T A`` with ``c_j = int_coil N/S phi_j``,
magnetic energy ``W = k int w(B)``, eddy loss ``P = k int sigma (dA/dt)^2``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .materials import AIR, COPPER
from .mesh import REGIONS, TaggedMesh

__all__ = ["Problem", "make_problem", "laplace_nu", "mass_sigma", "newton_term"]


def _forms():
    from skfem import BilinearForm, LinearForm
    from skfem.helpers import dot, grad

    @BilinearForm
    def laplace_nu(u, v, w):
        return w["nu"] * dot(grad(u), grad(v))

    @BilinearForm
    def mass_sigma(u, v, w):
        return w["sigma"] * u * v

    @BilinearForm
    def newton_term(u, v, w):
        ga = w["a"].grad
        return 2.0 * w["dnu"] * dot(ga, grad(u)) * dot(ga, grad(v))

    @LinearForm
    def coil_load(v, w):
        return w["turns_density"] * v

    return laplace_nu, mass_sigma, newton_term, coil_load


laplace_nu, mass_sigma, newton_term, _coil_load = _forms()


@dataclass
class Problem:
    """The assembled pieces of one geometry and mesh.

    Attributes
    ----------
    tm : TaggedMesh
    basis : skfem.CellBasis
    materials : dict
        Region name -> material.
    M : sparse matrix
        ``int sigma u v`` (per unit depth, half model; S/m times m^2).
    c : ndarray
        Coil vector ``int_coil (N / S_coil) phi_j`` (turns).
    k : float
        ``2 * depth`` (m): full model per half model per unit depth.
    free : ndarray of int
        Degrees of freedom not on the Dirichlet boundary.
    nonlinear : bool
    N : float
        Coil turns.
    """

    tm: TaggedMesh
    basis: Any  # skfem Basis (skfem is untyped)
    materials: dict
    M: Any  # scipy.sparse matrix
    c: np.ndarray
    k: float
    free: np.ndarray
    nonlinear: bool
    N: float

    @property
    def ndof(self) -> int:
        return self.basis.N

    # ---- reluctivity at quadrature points ----------------------------------------
    def _per_region(self, fn, b2):
        out = np.zeros_like(b2)
        for name, mat in self.materials.items():
            e = self.tm.elements(name)
            if e.size:
                out[e] = getattr(mat, fn)(b2[e])
        return out

    def b2(self, A) -> np.ndarray:
        """|B|^2 (T^2) at quadrature points, shape (nelements, nqp).

        Parameters
        ----------
        A : ndarray
            Nodal vector potential ``A_z``, Wb/m.
        """
        g = self.basis.interpolate(A).grad
        return g[0] ** 2 + g[1] ** 2

    def stiffness(self, A=None):
        """``int nu grad u . grad v`` with nu at the field ``A`` (any A if linear).

        Parameters
        ----------
        A : ndarray
            Nodal vector potential ``A_z``, Wb/m.
        """
        from skfem import asm

        b2 = self.b2(A) if (self.nonlinear and A is not None) else self._zero_qp()
        return asm(laplace_nu, self.basis, nu=self._per_region("nu", b2))

    def tangent(self, A):
        """Jacobian of ``K(A) A``: ``K(A) + 2 int nu' (grad A . grad u)(grad A . grad v)``.

        Parameters
        ----------
        A : ndarray
            Nodal vector potential ``A_z``, Wb/m.
        """
        from skfem import asm

        K = self.stiffness(A)
        if not self.nonlinear:
            return K
        b2 = self.b2(A)
        J = asm(newton_term, self.basis, dnu=self._per_region("dnu_db2", b2), a=self.basis.interpolate(A))
        return K + J

    def _zero_qp(self):
        return np.zeros((self.tm.mesh.t.shape[1], self.basis.X.shape[1]))

    # ---- post-processing -------------------------------------------------------------
    def psi(self, A) -> float:
        """Flux linkage of the coil (Wb).

        Parameters
        ----------
        A : ndarray
            Nodal vector potential ``A_z``, Wb/m.
        """
        return float(self.k * self.c @ A)

    def energy(self, A) -> float:
        """Magnetic energy of the full model, ``k int w(B)`` (J).

        Parameters
        ----------
        A : ndarray
            Nodal vector potential ``A_z``, Wb/m.
        """
        from skfem import Functional, asm

        w = self._per_region("energy_density", self.b2(A))
        return float(self.k * asm(Functional(lambda w: w["wd"]), self.basis, wd=w))

    def eddy_power(self, dA_dt) -> float:
        """Eddy-current loss ``k int sigma (dA/dt)^2`` (W).

        Parameters
        ----------
        dA_dt : ndarray
            Nodal ``dA_z/dt``, V/m.
        """
        return float(self.k * dA_dt @ (self.M @ dA_dt))

    def element_B(self, A) -> np.ndarray:
        """B = (dA/dy, -dA/dx) averaged per element, shape (2, nelements) (T).

        Parameters
        ----------
        A : ndarray
            Nodal vector potential ``A_z``, Wb/m.
        """
        g = self.basis.interpolate(A).grad.mean(axis=2)
        return np.array([g[1], -g[0]])

    def element_sigma(self) -> np.ndarray:
        """Conductivity of every element, S/m."""
        s = np.zeros(self.tm.mesh.t.shape[1])
        for name, mat in self.materials.items():
            s[self.tm.elements(name)] = mat.sigma
        return s


def make_problem(tm: TaggedMesh, N: float, core, armature, coil=COPPER, air=AIR) -> Problem:
    """Assemble mass, coil vector and Dirichlet set for ``tm``.

    Parameters
    ----------
    tm : TaggedMesh
    N : float
        Coil turns.
    core, armature, coil, air : material
        Materials of the regions (with their effective conductivities).
    """
    from skfem import Basis, ElementQuad1, asm

    basis = Basis(tm.mesh, ElementQuad1(), intorder=2)
    mats = {"air": air, "gap": air, "core": core, "coil": coil, "armature": armature}
    nqp = basis.X.shape[1]
    sig = np.zeros(tm.mesh.t.shape[1])
    for name, mat in mats.items():
        sig[tm.elements(name)] = mat.sigma
    M = asm(mass_sigma, basis, sigma=np.repeat(sig[:, None], nqp, axis=1))
    dens = np.where(tm.region == REGIONS["coil"], N / tm.geometry.coil_area, 0.0)
    c = asm(_coil_load, basis, turns_density=np.repeat(dens[:, None], nqp, axis=1))
    free = basis.complement_dofs(tm.mesh.boundary_nodes())
    nonlinear = any(not getattr(m, "linear", True) for m in mats.values())
    return Problem(
        tm, basis, mats, M.tocsr(), np.asarray(c), tm.geometry.symmetry_factor, free, nonlinear, float(N)
    )
