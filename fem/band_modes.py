"""The gap band in its modes along X: the band's Schur complement factorised on its two
boundary rows.

The band is a tensor grid of bilinear rectangles (``nx`` columns of nodes, ``ny =
n_gap + 1`` rows, all rows of one height), so its two gap-dependent matrices are
Kronecker products, ``S1 = Kx (x) My`` and ``S2 = Mx (x) Ky`` (1-D stiffness and mass
matrices along X and Y, ``My, Ky`` normalised to the top node). With the modes
``Kx phi = lambda Mx phi`` (``Phi^T Mx Phi = I``) and the change of unknowns
``a = (Phi (x) I) alpha`` both are block diagonal: per mode ``k`` the band is a chain
of ``ny`` unknowns with ``d_k(s) = s lambda_k My + Ky / s``. The band's fixed part
``C0`` (the Schur complement of the rest of the system) couples only the band's
boundary rows (its interior nodes belong to band elements only), so per gap
:class:`BandModes` eliminates the interior of every chain (``ny - 2`` unknowns, all
modes at once) and Cholesky-factorises the boundary matrix
``T(s) = C0^_JJ + diag_k e_k(s)`` of ``2 nx`` unknowns (``e_k``: the chain's 2 x 2
boundary matrix). The transformed ``C0^_JJ`` is formed once; per gap only ``4 nx``
entries change. Solves and the Neumann series' products run in modal unknowns; the
right-hand side goes in and the solution out by one product with ``Phi`` per row.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg.lapack import dpotrf as _potrf, dpotrs as _potrs

__all__ = ["BandModes"]


def _chain(n: int, off: float, end: float, mid: float) -> np.ndarray:
    """Tridiagonal ``n x n`` matrix: ``off`` off the diagonal, ``end`` at both ends,
    ``mid`` inside (a 1-D element matrix summed over a uniform chain)."""
    A = np.diag(np.full(n, mid)) + np.diag(np.full(n - 1, off), 1) + np.diag(np.full(n - 1, off), -1)
    A[0, 0] = A[-1, -1] = end
    return A


class BandModes:
    """Factorisations of ``C(s) = C0 + s S1 + S2 / s`` in the band's modes along X.

    Build with :meth:`build`, which returns None unless ``S1, S2`` are the Kronecker
    products of a full tensor grid (to rounding) and ``C0`` vanishes off its boundary
    rows.

    Parameters
    ----------
    C0 : ndarray (nb, nb)
        The fixed part (dense).
    perm : ndarray (ny, nx) of int
        Band position of the grid node (row ``iy``, column ``ix``).
    Kx, Mx : ndarray (nx, nx)
        ``S1``'s and ``S2``'s factors along X (scaled to the top row's node).
    My, Ky : ndarray (ny, ny)
        The normalised factors along Y.
    """

    def __init__(self, C0, perm, Kx, Mx, My, Ky):
        import scipy.linalg as sl

        ny, nx = perm.shape
        lam, Phi = sl.eigh(Kx, Mx)  # Phi^T Mx Phi = I, Phi^T Kx Phi = diag(lam)
        self.perm, self.ny, self.nx, self.nb = perm, ny, nx, perm.size
        self.Phi = np.ascontiguousarray(Phi)
        self.lam = lam
        self.My, self.Ky = My, Ky
        self.n_in = ny - 2
        # the transformed C0 on the boundary rows: J = [top modes, bottom modes]
        rows = np.r_[perm[0], perm[-1]]
        T2 = np.zeros((2 * nx, 2 * nx))
        P2 = (self.Phi, self.Phi)
        for a in range(2):
            for b in range(2):
                blk = C0[np.ix_(rows[a * nx : (a + 1) * nx], rows[b * nx : (b + 1) * nx])]
                T2[a * nx : (a + 1) * nx, b * nx : (b + 1) * nx] = P2[a].T @ blk @ P2[b]
        self._T0F = np.asfortranarray(0.5 * (T2 + T2.T))
        self._T = np.empty_like(self._T0F, order="F")
        k = np.arange(nx)
        # positions of e_k's four entries (top-top, top-bot, bot-top, bot-bot) in T
        top, bot = k, nx + k  # row (and column) of mode k's top and bottom unknown
        self._eF = np.r_[top * 2 * nx + top, bot * 2 * nx + top, top * 2 * nx + bot, bot * 2 * nx + bot]
        self._TF = self._T.reshape(-1, order="F")
        #: flops of a factorisation, to compare with the whole band's Cholesky
        self.flops = (2 * nx) ** 3 / 3 + 10.0 * nx * ny**3

    @classmethod
    def build(cls, C0, S1, S2, grid, rtol: float = 1e-12):
        """The modal factorisation of the band, or None when its structure does not hold.

        Parameters
        ----------
        C0 : ndarray (nb, nb)
            The fixed part.
        S1, S2 : sparse matrices (nb, nb)
            The band terms.
        grid : tuple of two ndarrays of int
            ``(ix, iy)``: column and row (0 at the top) of every band position.
        rtol : float
            Agreement of ``S1, S2`` with the Kronecker products, and zero level of
            ``C0``'s interior rows, relative to the largest entry (-).
        """
        ix, iy = (np.asarray(g) for g in grid)
        nb = C0.shape[0]
        nx, ny = int(ix.max()) + 1, int(iy.max()) + 1
        if ny < 2 or ix.size != nb or nx * ny != nb:
            return None
        perm = -np.ones((ny, nx), dtype=int)
        perm[iy, ix] = np.arange(nb)
        if (perm < 0).any():
            return None
        S1d, S2d = S1.toarray(), S2.toarray()
        top = perm[0]
        Kx, Mx = S1d[np.ix_(top, top)], S2d[np.ix_(top, top)]
        My = _chain(ny, 0.5, 1.0, 2.0)  # (h/6) [[2, 1], [1, 2]] per element, / (2h/6)
        Ky = _chain(ny, -1.0, 1.0, 2.0)  # (1/h) [[1, -1], [-1, 1]] per element, / (1/h)
        order = perm.T.ravel()  # (ix, iy) with iy fastest: the Kronecker order
        for S, A, Bm in ((S1d, Kx, My), (S2d, Mx, Ky)):
            ref = np.kron(A, Bm)
            if np.abs(S[np.ix_(order, order)] - ref).max() > rtol * max(np.abs(ref).max(), 1e-300):
                return None
        inner = perm[1:-1].ravel()
        if inner.size and np.abs(C0[inner]).max() > rtol * np.abs(C0).max():
            return None
        return cls(C0, perm, Kx, Mx, My, Ky)

    # -- modal unknowns ------------------------------------------------------------
    def to_modes(self, r: np.ndarray) -> np.ndarray:
        """``(Phi (x) I)^T r`` as a (ny, nx) array (the right-hand side in modes).

        Parameters
        ----------
        r : ndarray (nb,)
            A vector in band positions.
        """
        return r[self.perm] @ self.Phi

    def from_modes(self, zh: np.ndarray) -> np.ndarray:
        """``(Phi (x) I) z^`` in band positions (the solution from modes).

        Parameters
        ----------
        zh : ndarray (ny, nx)
            A vector in modal unknowns.
        """
        z = np.empty(self.nb)
        z[self.perm] = zh @ self.Phi.T
        return z

    def product(self, d1: float, d2: float, vh: np.ndarray) -> np.ndarray:
        """``(d1 S1 + d2 S2) v`` in modes: per mode ``(d1 lambda_k My + d2 Ky) v_k``.

        Parameters
        ----------
        d1, d2 : float
            Coefficients of ``S1`` and ``S2`` (-).
        vh : ndarray (ny, nx)
            A vector in modal unknowns.
        """
        return (self.My @ vh) * (d1 * self.lam) + d2 * (self.Ky @ vh)

    # -- factorisation and solve -----------------------------------------------------
    def _chains(self, s: float):
        """The per-mode chain blocks at ``s``: ``d_II`` (nx, m, m), ``d_IJ`` (nx, m, 2),
        ``d_JJ`` (nx, 2, 2) with ``m = ny - 2``."""
        D = s * self.lam[:, None, None] * self.My[None] + self.Ky[None] / s  # (nx, ny, ny)
        J = [0, self.ny - 1]
        m = slice(1, self.ny - 1)
        return D[:, m, m], D[:, m][:, :, J], D[:, J][:, :, J]

    def factor(self, s: float) -> tuple | None:
        """The factorisation at the gap ratio ``s`` (-), None if not positive definite.

        Parameters
        ----------
        s : float
            Gap ratio ``g / g_ref`` (-).
        """
        dII, dIJ, dJJ = self._chains(s)
        if self.n_in == 1:  # one interior row (n_gap = 2): scalars per mode
            inv = 1.0 / dII
            Y = inv * dIJ
            e = dJJ - np.swapaxes(dIJ, 1, 2) * Y
        elif self.n_in:
            inv = np.linalg.inv(dII)  # (nx, m, m): small, diagonally dominant chains
            Y = inv @ dIJ  # (nx, m, 2): d_II^-1 d_IJ per mode
            e = dJJ - np.swapaxes(dIJ, 1, 2) @ Y
        else:
            inv, Y, e = None, None, dJJ
        T = self._T
        T[...] = self._T0F
        self._TF[self._eF] += np.r_[e[:, 0, 0], e[:, 0, 1], e[:, 1, 0], e[:, 1, 1]]
        c, info = _potrf(T, lower=1, clean=0, overwrite_a=1)
        if info != 0:
            return None
        Yt = None if Y is None else np.ascontiguousarray(np.swapaxes(Y, 1, 2))
        return c, inv, Y, Yt

    def solve(self, fac: tuple, rh: np.ndarray) -> np.ndarray:
        """``C(s)^-1 r`` in modes with :meth:`factor`'s ``fac``: block elimination per
        mode, ``z_J = T^-1 (r_J - Y^T r_I)``, ``z_I = d_II^-1 r_I - Y z_J``.

        Parameters
        ----------
        fac : tuple
            From :meth:`factor`.
        rh : ndarray (ny, nx)
            Right-hand side in modes (:meth:`to_modes`).
        """
        c, inv, Y, Yt = fac
        nx = self.nx
        zh = np.empty((self.ny, nx))
        if self.n_in:
            rI = rh[1:-1].T[:, :, None]  # (nx, m, 1)
            corr = (Yt @ rI)[:, :, 0]  # (nx, 2): Y^T r_I
            rJ = np.concatenate((rh[0] - corr[:, 0], rh[-1] - corr[:, 1]))
        else:
            rJ = np.concatenate((rh[0], rh[-1]))
        zJ = _potrs(c, rJ, lower=1)[0]
        zh[0], zh[-1] = zJ[:nx], zJ[nx:]
        if self.n_in:
            zJk = zJ.reshape(2, nx).T[:, :, None]  # (nx, 2, 1)
            zh[1:-1] = ((inv @ rI) - Y @ zJk)[:, :, 0].T
        return zh
