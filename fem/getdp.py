"""The project's fixed-armature transient as a GetDP model, on the project's own mesh.

An independent second implementation of the same equations (``fem.assembly``), for
``benchmarks/fem_vs_getdp.py`` and its test: 2-D planar magnetodynamics in ``A_z``
(GetDP ``Form1P``, ``BF_PerpendicularEdge`` on the bilinear quadrangles), eddy currents
in the conducting regions, and the stranded coil coupled to its circuit through a
global current ``I`` and voltage ``U`` (``BF_RegionZ``)::

    int nu grad A . grad v + d/dt int sigma A v - i int_coil (N / S) v = 0
    k d/dt int_coil (N / S) A + R i = V

(half model, ``k = 2 depth``, ``R`` the coil's and the source's resistance, ``V`` a
constant source). :func:`write_msh2` writes a :class:`fem.mesh.TaggedMesh` as Gmsh
MSH 2.2 (quadrangles tagged by region, the Dirichlet nodes as point elements), so both
programs solve on the identical mesh; :func:`write_pro` writes the model from the
geometry, materials and circuit; :func:`run_getdp` runs it (implicit Euler,
``TimeLoopTheta`` with theta = 1, the factorisation of the first step reused by
``GenerateRHS`` / ``SolveAgain``) and reads ``i(t)`` and ``psi(t)``.
"""

from __future__ import annotations

import resource
import shutil
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .mesh import REGIONS, TaggedMesh

__all__ = ["GetDPRun", "getdp_available", "write_msh2", "write_pro", "run_getdp"]

#: physical tag of the Dirichlet nodes (region tags are ``REGIONS[name] + 1``)
BOUNDARY_TAG = 100


def getdp_available() -> bool:
    """GetDP is on the PATH."""
    return shutil.which("getdp") is not None


def write_msh2(tm: TaggedMesh, path: str | Path) -> Path:
    """Write ``tm`` as an ASCII Gmsh MSH 2.2 file.

    Parameters
    ----------
    tm : TaggedMesh
        Quadrilateral mesh with a region per element.
    path : path-like
        File to write.

    Returns
    -------
    Path
        Nodes numbered from 1 in the project's order; quadrangles (type 3, counter-
        clockwise) with physical tag ``REGIONS[region] + 1``; every boundary node (the
        project's Dirichlet set, ``A_z = 0``) a point element (type 15) of tag
        :data:`BOUNDARY_TAG`.
    """
    m = tm.mesh
    p, t = m.p, m.t.copy()
    x, y = p[0, t], p[1, t]  # (4, nel)
    area2 = (x[0] - x[2]) * (y[1] - y[3]) - (x[1] - x[3]) * (y[0] - y[2])
    t[:, area2 < 0] = t[::-1, area2 < 0]  # counter-clockwise
    bnd = np.asarray(m.boundary_nodes())
    lines = ["$MeshFormat", "2.2 0 8", "$EndMeshFormat", "$Nodes", str(p.shape[1])]
    lines += [f"{j + 1} {float(p[0, j])!r} {float(p[1, j])!r} 0" for j in range(p.shape[1])]
    lines += ["$EndNodes", "$Elements", str(t.shape[1] + bnd.size)]
    k = 0
    for j in bnd:
        k += 1
        lines.append(f"{k} 15 2 {BOUNDARY_TAG} {BOUNDARY_TAG} {j + 1}")
    for e in range(t.shape[1]):
        k += 1
        tag = int(tm.region[e]) + 1
        lines.append(f"{k} 3 2 {tag} {tag} " + " ".join(str(v + 1) for v in t[:, e]))
    lines.append("$EndElements")
    path = Path(path)
    path.write_text("\n".join(lines) + "\n")
    return path


#: the GetDP model past its groups and functions: constraints, spaces, formulation,
#: resolution (factors reused with ``reuse = 1``) and the outputs i(t), psi(t)
_PRO_STATIC = """Constraint {
  { Name Dirichlet; Case { { Region Bnd; Value 0.0; } } }
  { Name Voltage; Case { { Region R_coil; Value -Vs[]; } } }
}
Jacobian { { Name Vol; Case { { Region All; Jacobian Vol; } } } }
Integration {
  { Name I1; Case { { Type Gauss; Case { { GeoElement Quadrangle; NumberOfPoints 4; } } } } }
}
FunctionSpace {
  { Name Hcurl_a; Type Form1P;
    BasisFunction { { Name se; NameOfCoef ae; Function BF_PerpendicularEdge;
      Support Domain; Entity NodesOf[All]; } }
    Constraint { { NameOfCoef ae; EntityType NodesOf; NameOfConstraint Dirichlet; } }
  }
  { Name Hregion_i; Type Vector;
    BasisFunction { { Name sr; NameOfCoef ir; Function BF_RegionZ; Support DomainB; Entity DomainB; } }
    GlobalQuantity { { Name Ib; Type AliasOf; NameOfCoef ir; }
      { Name Ub; Type AssociatedWith; NameOfCoef ir; } }
    Constraint { { NameOfCoef Ub; EntityType Region; NameOfConstraint Voltage; } }
  }
}
Formulation {
  { Name MagDyn; Type FemEquation;
    Quantity {
      { Name a; Type Local; NameOfSpace Hcurl_a; }
      { Name ir; Type Local; NameOfSpace Hregion_i; }
      { Name Ub; Type Global; NameOfSpace Hregion_i [Ub]; }
      { Name Ib; Type Global; NameOfSpace Hregion_i [Ib]; }
    }
    Equation {
      Galerkin { [ nu[] * Dof{d a}, {d a} ]; In Domain; Jacobian Vol; Integration I1; }
      Galerkin { DtDof [ sigma[] * Dof{a}, {a} ]; In DomainC; Jacobian Vol; Integration I1; }
      Galerkin { [ -Ns[] / Sc[] * Dof{ir}, {a} ]; In DomainB; Jacobian Vol; Integration I1; }
      Galerkin { DtDof [ kg[] * Ns[] / Sc[] * Dof{a}, {ir} ]; In DomainB;
        Jacobian Vol; Integration I1; }
      Galerkin { [ Rc[] / Sc[] * Dof{ir}, {ir} ]; In DomainB; Jacobian Vol; Integration I1; }
      GlobalTerm { [ Dof{Ub}, {Ib} ]; In DomainB; }
    }
  }
}
Resolution {
  { Name MagDyn;
    System { { Name A; NameOfFormulation MagDyn; } }
    Operation {
      InitSolution[A];
      Test[reuse] { GenerateSeparate[A]; }
      TimeLoopTheta[0.0, T_stop, dt, 1.0] {
        Test[reuse] { Update[A]; Test[$TimeStep > 1] { SolveAgain[A]; } { Solve[A]; } }
        { Generate[A]; Solve[A]; }
        SaveSolution[A];
      }
    }
  }
}
PostProcessing {
  { Name MagDyn; NameOfFormulation MagDyn;
    Quantity {
      { Name I; Value { Term { [ {Ib} ]; In DomainB; } } }
      { Name psi; Value { Integral { [ kg[] * Ns[] / Sc[] * CompZ[{a}] ];
        In DomainB; Jacobian Vol; Integration I1; } } }
    }
  }
}
PostOperation {
  { Name Out; NameOfPostProcessing MagDyn;
    Operation {
      Print[ I, OnRegion R_coil, Format Table, File "i.txt" ];
      Print[ psi[R_coil], OnGlobal, Format Table, File "psi.txt" ];
    }
  }
}
"""


def write_pro(path: str | Path, materials: dict, N: float, S: float, k: float, R: float, V: float) -> Path:
    """Write the GetDP model (see the module docstring).

    Parameters
    ----------
    path : path-like
        The ``.pro`` file.
    materials : dict
        Region name -> material with ``mu_r`` and ``sigma`` (linear).
    N : float
        Coil turns.
    S : float
        Coil cross-section of the half model, m^2 (the project's ``coil_area``).
    k : float
        Full model per half model per unit depth, m (``2 depth``).
    R : float
        Circuit resistance, ohm.
    V : float
        Source voltage, V.
    """
    tags = {name: REGIONS[name] + 1 for name in materials}
    conducting = [n for n, m in materials.items() if m.sigma > 0]
    groups = "\n".join(f"  R_{n} = Region[{tags[n]}];" for n in materials)
    nu = "\n".join(f"  nu[R_{n}] = {1.0 / float(materials[n].mu_r)!r} / mu0;" for n in materials)
    sig = "\n".join(f"  sigma[R_{n}] = {float(materials[n].sigma)!r};" for n in conducting)
    text = f"""// written by fem/getdp.py: the project's fixed-armature transient
DefineConstant[ dt = 5e-4, T_stop = 1e-3, reuse = 1 ];
Group {{
{groups}
  Bnd = Region[{BOUNDARY_TAG}];
  Domain = Region[{{{", ".join(f"R_{n}" for n in materials)}}}];
  DomainC = Region[{{{", ".join(f"R_{n}" for n in conducting)}}}];
  DomainB = Region[{{R_coil}}];
}}
Function {{
  mu0 = 4e-7 * Pi;
{nu}
{sig}
  Ns[] = {float(N)!r};
  Sc[] = {float(S)!r};
  kg[] = {float(k)!r};
  Rc[] = {float(R)!r};
  Vs[] = {float(V)!r};
}}
"""
    text += _PRO_STATIC
    path = Path(path)
    path.write_text(text)
    return path


@dataclass
class GetDPRun:
    """A GetDP transient, after every step.

    Parameters
    ----------
    time : ndarray
        Instants, s.
    i : ndarray
        Coil current, A.
    psi : ndarray
        Flux linkage, Wb.
    wall : float
        Wall time of the ``-solve`` call (mesh reading, assembly, steps), s.
    cpu : float
        CPU time (user + system) of the ``-solve`` process, s: on a shared machine
        the measure that preemption does not inflate.
    """

    time: np.ndarray
    i: np.ndarray
    psi: np.ndarray
    wall: float
    cpu: float = float("nan")


def _table(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(time, value) columns of a GetDP ``Format Table`` file (the last column)."""
    rows = [ln.split() for ln in path.read_text().splitlines() if ln.strip()]
    return np.array([float(r[0]) for r in rows]), np.array([float(r[-1]) for r in rows])


def _children_cpu() -> float:
    """User + system CPU time of this process's finished children so far, s."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_getdp(pro: Path, msh: Path, dt: float, n_steps: int, reuse: bool = True) -> GetDPRun:
    """Run the model ``pro`` on ``msh`` for ``n_steps`` implicit-Euler steps of ``dt`` (s).

    Parameters
    ----------
    pro, msh : Path
        Files of :func:`write_pro` and :func:`write_msh2`.
    dt : float
        Time step, s.
    n_steps : int
        Steps.
    reuse : bool
        Factorise once (``GenerateRHS`` + ``SolveAgain`` after the first step).
    """
    cwd = pro.parent
    setn = [
        "-setnumber", "dt", repr(dt),
        "-setnumber", "T_stop", repr(dt * (n_steps - 0.5)),
        "-setnumber", "reuse", "1" if reuse else "0",
    ]  # fmt: skip
    base = ["getdp", str(pro), "-msh", str(msh), *setn, "-v", "1"]
    c0 = _children_cpu()
    t0 = time.perf_counter()
    subprocess.run(base + ["-solve", "MagDyn"], cwd=cwd, check=True, capture_output=True)
    wall = time.perf_counter() - t0
    cpu = _children_cpu() - c0
    subprocess.run(base + ["-pos", "Out"], cwd=cwd, check=True, capture_output=True)
    t, i = _table(cwd / "i.txt")
    _, psi = _table(cwd / "psi.txt")
    return GetDPRun(t, i, psi, wall, cpu)
