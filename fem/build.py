"""From plain parameters to an assembled :class:`~fem.assembly.Problem`.

:class:`MaterialSpec` names the core and armature materials and their lamination;
:func:`build_problem` checks the geometry, meshes it (graded to, and refusing a mesh too
coarse for, the skin depth of every conducting part) and assembles.
"""

from __future__ import annotations

from dataclasses import dataclass

from .assembly import Problem, make_problem
from .errors import MaterialError
from .geometry import EcoreGeometry
from .materials import LinearMaterial, bh_material, lamination_conductivity
from .mesh import MeshSpec, build_mesh, skin_depth

__all__ = ["MaterialSpec", "build_problem", "armature_material", "core_material", "mesh_for", "initial_mu_r"]


@dataclass(frozen=True)
class MaterialSpec:
    """Materials of the lock.

    Parameters
    ----------
    armature : {"laminated", "partial", "solid"}
        Lamination of the armature plate.
    partial_factor : float
        Conductivity factor of a partially laminated part, armature or core (-).
    core : {"laminated", "partial", "solid"}
        Lamination of the E-core (default laminated: conductivity 0, as before).
    core_model, armature_model : {"linear", "bh"}
        Constant permeability or the B-H curve.
    core_mu_r, armature_mu_r : float
        Relative permeabilities of the linear models (-).
    armature_sigma : float
        Conductivity of the solid armature steel (S/m).
    core_sigma : float
        Conductivity of the solid core steel (S/m).
    end_factor : float
        Factor (0, 1] on the conductivity of every conducting part for its finite depth
        (:func:`fem.end_effects.plate_end_factor`; 1: the planar model).
    core_bh, armature_bh : str
        Library B-H curves (see :mod:`fem.materials`).
    """

    armature: str = "solid"
    partial_factor: float = 0.1
    core_model: str = "linear"
    armature_model: str = "linear"
    core_mu_r: float = 680.0
    armature_mu_r: float = 1000.0
    armature_sigma: float = 7.0e6
    core_bh: str = "M940-100A"
    armature_bh: str = "1010"
    core: str = "laminated"
    core_sigma: float = 7.0e6
    end_factor: float = 1.0

    def __post_init__(self):
        for k in ("core_model", "armature_model"):
            if getattr(self, k) not in ("linear", "bh"):
                raise MaterialError(
                    f"materials.{k} = {getattr(self, k)!r}: expected 'linear' or 'bh'", k, getattr(self, k)
                )
        lamination_conductivity(1.0, self.armature, self.partial_factor)
        lamination_conductivity(1.0, self.core, self.partial_factor, part="core")
        if not (isinstance(self.end_factor, (int, float)) and 0 < self.end_factor <= 1):
            raise MaterialError(
                f"end_factor = {self.end_factor!r}: must be in (0, 1]", "end_factor", self.end_factor
            )
        for k in ("armature_sigma", "core_sigma"):
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and v >= 0 and v < float("inf")):
                raise MaterialError(f"materials.{k} = {v!r}: must be a number >= 0 (S/m)", k, v)


def armature_material(ms: MaterialSpec):
    """The armature material of ``ms`` with its effective (lamination) conductivity.

    Parameters
    ----------
    ms : MaterialSpec

    Returns
    -------
    LinearMaterial or BHMaterial
    """
    sigma = ms.end_factor * lamination_conductivity(ms.armature_sigma, ms.armature, ms.partial_factor)
    if ms.armature_model == "bh":
        return bh_material(ms.armature_bh, sigma)
    return LinearMaterial("armature steel", ms.armature_mu_r, sigma)


def core_material(ms: MaterialSpec):
    """The core material of ``ms`` with its effective (lamination) conductivity.

    A laminated core has conductivity 0 (eddy currents across the sheets neglected), a
    partial one ``partial_factor * core_sigma``, a solid one ``core_sigma``.

    Parameters
    ----------
    ms : MaterialSpec

    Returns
    -------
    LinearMaterial or BHMaterial
    """
    sigma = ms.end_factor * lamination_conductivity(ms.core_sigma, ms.core, ms.partial_factor, part="core")
    if ms.core_model == "bh":
        return bh_material(ms.core_bh, sigma)
    return LinearMaterial(f"{ms.core} core", ms.core_mu_r, sigma)


def initial_mu_r(mat) -> float:
    """Relative permeability (-) of ``mat`` at small B (its ``mu_r`` if linear).

    Parameters
    ----------
    mat : LinearMaterial or B-H material
        A material of :func:`armature_material` or :func:`core_material`.
    """
    return mat.mu_r if getattr(mat, "linear", True) else mat.mu_r_initial


def mesh_for(geom: EcoreGeometry, spec: MeshSpec, core, armature):
    """The tagged mesh of ``geom`` graded for the skin depths of ``core`` and ``armature``.

    Parameters
    ----------
    geom : EcoreGeometry
    spec : MeshSpec
    core, armature : LinearMaterial or BHMaterial
        Materials with their effective conductivities (S/m).

    Returns
    -------
    TaggedMesh
    """
    return build_mesh(
        geom,
        spec,
        skin_depth(initial_mu_r(armature), armature.sigma, spec.skin_time),
        core_skin_depth=skin_depth(initial_mu_r(core), core.sigma, spec.skin_time),
    )


def build_problem(
    geom: EcoreGeometry, N: float, ms: MaterialSpec = MaterialSpec(), spec: MeshSpec = MeshSpec()
) -> Problem:
    """Mesh and assemble the lock of ``geom`` with ``N`` turns.

    Parameters
    ----------
    geom : EcoreGeometry
    N : float
        Coil turns.
    ms : MaterialSpec
        Materials and lamination.
    spec : MeshSpec
        Mesh sizes; refused if too coarse for a conducting part's skin depth.

    Returns
    -------
    Problem

    Examples
    --------
    >>> from fem.statics import solve_static
    >>> P = build_problem(EcoreGeometry(), 870, spec=MeshSpec(h_core=3e-3, h_air=2e-2,
    ...                                                      h_skin=1.5e-4))
    >>> 19.0 < solve_static(P, 0.0216).L < 22.0      # Table 5.3: L_c = 20 H
    True
    """
    arm, core = armature_material(ms), core_material(ms)
    return make_problem(mesh_for(geom, spec, core, arm), N, core, arm)
