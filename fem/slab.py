"""1-D magnetic diffusion into a conducting slab: analytic series and FEM solution.

The slab ``-a < X < a`` (conductivity ``sigma``, permeability ``mu``) is at rest with no
field until, at ``t = 0``, the surface field steps to ``B0``. By symmetry we solve
``0 < X < a`` with ``A_z(0) = 0`` and the surface field as the natural boundary
condition ``nu dA/dn = -H0`` at ``X = a`` (``B_y = -dA/dX``). The FEM uses the lock's own
forms (:mod:`fem.assembly`), element (bilinear quads, one row) and time stepper
(:mod:`fem.timestep`), so it is an oracle of the whole transient machinery.

Analytic (separation of variables)::

    B(X, t) / B0 = 1 - sum_n 4 (-1)^n / ((2n+1) pi) exp(-(2n+1)^2 t / tau) cos((2n+1) pi X / 2a)
    Phi(t) / (B0 a) = 1 - sum_n 8 / ((2n+1)^2 pi^2) exp(-(2n+1)^2 t / tau)
    tau = 4 a^2 mu sigma / pi^2
"""

from __future__ import annotations

import numpy as np

from .assembly import laplace_nu, mass_sigma
from .timestep import Stepper

__all__ = ["slab_B", "slab_flux", "solve_slab"]


def _tau(a, mu, sigma):
    return 4 * a * a * mu * sigma / np.pi**2


def slab_B(X, t, a=1.0, mu=1.0, sigma=1.0, B0=1.0, terms=400):
    """Analytic B_y(X, t) (T) in the slab after the surface step ``B0``.

    Parameters
    ----------
    X : array_like
        Positions in ``[0, a]`` (m).
    t : float
        Time after the step (s).
    a, mu, sigma, B0 : float
        Half thickness (m), permeability (H/m), conductivity (S/m), surface field (T).
    terms : int
        Terms of the series.

    Examples
    --------
    >>> round(float(slab_B(1.0, 0.05)[0]), 6)   # the surface value is B0
    1.0
    """
    n = np.arange(terms)[:, None]
    k = 2 * n + 1
    X = np.atleast_1d(np.asarray(X, float))[None, :]
    s = (
        4
        * (-1.0) ** n
        / (k * np.pi)
        * np.exp(-(k**2) * t / _tau(a, mu, sigma))
        * np.cos(k * np.pi * X / (2 * a))
    )
    return B0 * (1 - s.sum(axis=0))


def slab_flux(t, a=1.0, mu=1.0, sigma=1.0, B0=1.0, terms=400):
    """Analytic flux per unit depth in ``0 < X < a``, ``int_0^a B dX`` (Wb/m).

    Parameters
    ----------
    t : float
        Time after the step (s).
    a, mu, sigma, B0 : float
        Half thickness (m), permeability (H/m), conductivity (S/m), surface field (T).
    terms : int
        Terms of the series.
    """
    k = 2 * np.arange(terms) + 1
    return B0 * a * (1 - np.sum(8 / (k**2 * np.pi**2) * np.exp(-(k**2) * t / _tau(a, mu, sigma))))


def solve_slab(nx: int, dt: float, T: float, scheme: str = "bdf2", a=1.0, mu=1.0, sigma=1.0, B0=1.0):
    """FEM solution at time ``T``.

    Parameters
    ----------
    nx : int
        Elements across the half slab.
    dt : float
        Time step (s).
    T : float
        End time (s), a multiple of ``dt``.
    scheme : {"bdf2", "euler"}
    a, mu, sigma, B0 : float
        Half thickness (m), permeability (H/m), conductivity (S/m), surface field (T).

    Returns
    -------
    Xc : ndarray
        Element centres (m).
    B : ndarray
        B_y per element (T).
    flux : float
        ``-A(a)`` (Wb/m).
    err_L2 : float
        Relative L2 error of B over the slab, ``||B - B_exact|| / (B0 sqrt(a))``, with a
        3-point Gauss rule per element.
    """
    from skfem import Basis, ElementQuad1, FacetBasis, LinearForm, MeshQuad1, asm

    mesh = MeshQuad1.init_tensor(np.linspace(0.0, a, nx + 1), np.array([0.0, a / nx]))
    basis = Basis(mesh, ElementQuad1(), intorder=4)
    ones = np.ones((mesh.t.shape[1], basis.X.shape[1]))
    K = asm(laplace_nu, basis, nu=ones / mu).tocsr()
    M = asm(mass_sigma, basis, sigma=ones * sigma).tocsr()
    right = FacetBasis(mesh, ElementQuad1(), facets=mesh.facets_satisfying(lambda x: np.isclose(x[0], a)))
    H0 = B0 / mu
    g = asm(LinearForm(lambda v, w: -H0 * v), right)
    left = basis.get_dofs(lambda x: np.isclose(x[0], 0.0)).all()
    free = basis.complement_dofs(left)
    Kf, Mf, gf = K[free][:, free], M[free][:, free], g[free]
    n_steps = int(round(T / dt))
    st = Stepper(Mf, lambda t: gf, Kx=Kf, scheme=scheme)
    uf = st.run(np.zeros(free.size), dt, n_steps)
    A = np.zeros(basis.N)
    A[free] = uf
    dA = basis.interpolate(A).grad[0]  # (nelem, nqp)
    Bq = -dA
    Xq = basis.mapping.F(basis.X)[0]  # physical X of the quadrature points
    Bex = slab_B(Xq.ravel(), T, a, mu, sigma, B0).reshape(Xq.shape)
    err = np.sqrt(np.sum(basis.dx * (Bq - Bex) ** 2) / (a / nx)) / (B0 * np.sqrt(a))
    Xc = mesh.p[0, mesh.t].mean(axis=0)
    flux = -A[basis.get_dofs(lambda x: np.isclose(x[0], a)).all()].mean()
    return Xc, Bq.mean(axis=1), float(flux), float(err)
