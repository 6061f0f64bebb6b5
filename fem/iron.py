"""Vectorised assembly of the B-H regions: their load ``K_iron(A) A``, tangent and energy.

The B-H regions (core, armature) keep their element shapes when the armature moves
(:mod:`fem.motion`), so their basis gradients and quadrature weights are computed once.
With bilinear quadrilaterals and the 2 x 2 Gauss rule of :func:`fem.assembly.make_problem`
the element matrices are sums over the quadrature points ``q`` of
``nu_q dx_q grad phi_i . grad phi_j`` with fixed geometric factors, so

* the load ``N(A) = K_iron(A) A`` is ``sum_q nu_q dx_q (grad A . grad phi_i)``, scattered
  to the nodes (no matrix is formed);
* the tangent ``dN/dA = K_iron(A) + 2 int nu' (grad A . grad u)(grad A . grad v)``
  (:meth:`fem.assembly.Problem.tangent` restricted to these regions) is one COO build;
* the energy ``int w(|B|^2)`` and ``int nu |B|^2`` (``= A . N(A)``) are sums over the
  quadrature points.

No scikit-fem assembly runs after the set-up. :class:`IronPart` is checked against
:meth:`~fem.assembly.Problem.stiffness` and :meth:`~fem.assembly.Problem.tangent`
(``tests/fem/test_fem_iron.py``).
"""

from __future__ import annotations

import numpy as np

from .assembly import Problem

__all__ = ["IronPart"]


class IronPart:
    """The B-H (field-dependent) regions of a problem, assembled with numpy.

    Parameters
    ----------
    P : Problem
        The assembled problem (reference mesh); its regions whose material is not
        ``linear`` form the part.
    """

    def __init__(self, P: Problem):
        from skfem import Basis, ElementQuad1

        tm = P.tm
        groups, elems = [], []
        n = 0
        for name, mat in P.materials.items():
            e = tm.elements(name)
            if e.size and not getattr(mat, "linear", True):
                groups.append((slice(n, n + e.size), mat))
                elems.append(e)
                n += e.size
        self.elements = np.concatenate(elems) if elems else np.zeros(0, dtype=int)
        self.groups = groups
        self.ndof = P.ndof
        self.t = tm.mesh.t[:, self.elements]  # (4, ne) nodes of the part's elements
        self.nodes = np.unique(self.t)
        if self.elements.size:
            # the same element and quadrature as fem.assembly.make_problem (intorder 2)
            bb = Basis(tm.mesh, ElementQuad1(), intorder=2, elements=self.elements)
            self.G = np.stack([bb.basis[i][0].grad for i in range(self.t.shape[0])])  # (4,2,ne,nq)
            self.dx = np.asarray(bb.dx)  # (ne, nq) quadrature weights times |det J|, m^2
        else:
            self.G, self.dx = np.zeros((4, 2, 0, 1)), np.zeros((0, 1))
        import scipy.sparse as sp

        nl, ne, nq = self.t.shape[0], self.dx.shape[0], self.dx.shape[1]
        # grad A at the quadrature points as one sparse product: D[(k, e, q), t[i, e]] =
        # d phi_i / d x_k (e, q); the load is then D^T (w D A)
        rows = np.broadcast_to(np.arange(2 * ne * nq).reshape(1, 2, ne, nq), self.G.shape)
        cols = np.broadcast_to(self.t[:, None, :, None], self.G.shape)
        self._D = sp.csr_matrix(
            (self.G.ravel(), (rows.ravel(), cols.ravel())), shape=(2 * ne * nq, self.ndof)
        )
        self._DT = self._D.T.tocsr()
        self._rows = np.repeat(self.t, nl, axis=0).ravel()  # (i, j, e) -> node t[i, e]
        self._cols = np.tile(self.t, (nl, 1)).ravel()  # (i, j, e) -> node t[j, e]

    def _per(self, fn: str, b2: np.ndarray) -> np.ndarray:
        out = np.empty_like(b2)
        for sl, mat in self.groups:
            out[sl] = getattr(mat, fn)(b2[sl])
        return out

    def _fields(self, A: np.ndarray):
        """``grad A`` (2, ne, nq) and ``|B|^2`` (ne, nq) at the quadrature points."""
        gA = (self._D @ np.asarray(A)).reshape(2, *self.dx.shape)
        return gA, gA[0] ** 2 + gA[1] ** 2

    def load(self, A: np.ndarray) -> np.ndarray:
        """``N(A) = K_iron(A) A`` over all degrees of freedom (A/m per unit depth).

        Parameters
        ----------
        A : ndarray
            Nodal ``A_z`` (Wb/m) of all degrees of freedom (only the part's nodes read).
        """
        return self.evaluate(A)[0]

    def evaluate(self, A: np.ndarray) -> tuple:
        """``(N(A), |B|^2, nu)``: the load and the quadrature-point values it used (for
        :meth:`energy_and_work` of the same field without evaluating ``nu`` again).

        Parameters
        ----------
        A : ndarray
            Nodal ``A_z`` (Wb/m) of all degrees of freedom.
        """
        gA, b2 = self._fields(A)
        nu = self._per("nu", b2)
        return self._DT @ (gA * (nu * self.dx)).ravel(), b2, nu

    def _matrix(self, vals: np.ndarray):
        import scipy.sparse as sp

        return sp.csr_matrix((vals.ravel(), (self._rows, self._cols)), shape=(self.ndof, self.ndof))

    def stiffness(self, A: np.ndarray | None = None):
        """``K_iron(A) = int nu(|B|^2) grad u . grad v`` over the part (sparse, ndof^2).

        Parameters
        ----------
        A : ndarray, optional
            Nodal ``A_z`` (Wb/m); omitted: the zero-field reluctivity.
        """
        b2 = self._fields(A)[1] if A is not None else np.zeros_like(self.dx)
        w = self._per("nu", b2) * self.dx
        return self._matrix(np.einsum("eq,ikeq,jkeq->ije", w, self.G, self.G))

    def tangent(self, A: np.ndarray):
        """``dN/dA = K_iron(A) + 2 int nu' (grad A . grad u)(grad A . grad v)`` (sparse).

        Parameters
        ----------
        A : ndarray
            Nodal ``A_z`` (Wb/m) of all degrees of freedom.
        """
        gA, b2 = self._fields(A)
        w = self._per("nu", b2) * self.dx
        w2 = 2.0 * self._per("dnu_db2", b2) * self.dx
        gi = np.einsum("keq,ikeq->ieq", gA, self.G)
        vals = np.einsum("eq,ikeq,jkeq->ije", w, self.G, self.G) + np.einsum("eq,ieq,jeq->ije", w2, gi, gi)
        return self._matrix(vals)

    def energy(self, A: np.ndarray) -> float:
        """``int w(|B|^2)`` over the part (J/m per unit depth, half model).

        Parameters
        ----------
        A : ndarray
            Nodal ``A_z`` (Wb/m) of all degrees of freedom.
        """
        b2 = self._fields(A)[1]
        return float(np.sum(self._per("energy_density", b2) * self.dx))

    def energy_and_work(self, A: np.ndarray, at: tuple | None = None) -> tuple[float, float]:
        """``int w(|B|^2)`` and ``int nu |B|^2 = A . N(A)`` over the part (J/m each).

        Parameters
        ----------
        A : ndarray
            Nodal ``A_z`` (Wb/m) of all degrees of freedom.
        at : tuple, optional
            ``(|B|^2, nu)`` of ``A`` from :meth:`evaluate` (not evaluated again).
        """
        b2, nu = at if at is not None else (self._fields(A)[1], None)
        nu = self._per("nu", b2) if nu is None else nu
        w = float(np.sum(self._per("energy_density", b2) * self.dx))
        return w, float(np.sum(nu * b2 * self.dx))
