"""Fig 6.3: the field of the solid armature as it leaves the pole face (FEM, 16 N
separation of Table 5.2). The thesis shows flux-line snapshots; we write their numbers:
profiles across the armature thickness, half-way between the centre and the outer leg
(the armature carries the flux sideways there), of ``B_X`` (T) and the eddy current
density ``J_eddy = -sigma dA/dt`` (A/m^2) at 0, 12, 20 and 28 ms. Notes: per snapshot
the opening, the coil flux per turn, the flux carried by the armature at that section
and their ratio, ``|B_X|`` at the pole-side surface against the mid-thickness, and
the largest eddy current density. Measured: as the armature leaves, the eddy currents
grow at the surface (0 -> 0.19 MA/m^2 at 20 ms, within about 3 mm of it) and their own
field reverses ``B_X`` just inside the surface (+0.05 T at stand-by, -0.17 T at 20 ms,
-0.27 T at 28 ms, while mid-thickness stays near +0.03 T): a flux closing around the
eddy-current sheet inside the armature, the "induced magnetic field ... especially on
the surface" of the thesis. The net flux across the section follows the coil flux (its
share falls from 0.49 to 0.45). The flux-line pictures themselves are ``flux_lines.png`` /
``fields.xdmf`` of ``selfsense fem run data/fem/cases/separation.toml``."""

import numpy as np

from ..gallery import fem as _fem
from ..gallery.figure import Curve, FigureData, Panel

FIGURE = "6.3"
TITLE = "Field in the solid armature as it leaves the pole face (FEM)"
TIMES = (0.0, 0.012, 0.020, 0.028)  # s


def profiles(fr, times=TIMES):
    """(label, depth, B_X, J_eddy, notes) per snapshot nearest each of ``times``."""
    from fem.fields import cell_fields

    P, g = fr.P, fr.fi.geometry
    m = P.tm.mesh
    X_c = g.w_centre_half + g.w_window / 2
    cen = m.p[:, m.t].mean(axis=1)
    arm = P.tm.elements("armature")
    col_x = cen[0, arm][np.argmin(abs(cen[0, arm] - X_c))]
    sel = arm[np.isclose(cen[0, arm], col_x)]
    sel = sel[np.argsort(-cen[1, sel])]
    depth = -g.gap - cen[1, sel]  # below the pole-side surface, m
    Y_top, Y_bot = -g.gap, -g.gap - g.armature_thickness
    node_top = np.argmin(abs(m.p[0] - col_x) + abs(m.p[1] - Y_top))
    node_bot = np.argmin(abs(m.p[0] - col_x) + abs(m.p[1] - Y_bot))
    snaps = fr.res.snapshots
    keys = sorted(snaps)
    out = []
    for t in times:
        j = min(keys, key=lambda k: abs(snaps[k][0] - t))
        ts, A, Ad, x = snaps[j]
        cf = cell_fields(P, A, Ad, x)
        BX, J = cf["B"][sel, 0], cf["J_eddy"][sel]
        phi_arm = g.depth * abs(A[node_top] - A[node_bot])  # Wb, one side
        phi_coil = fr.res.columns["phi"][j]
        mid = np.argmin(abs(depth - g.armature_thickness / 2))
        out.append(
            (
                f"t = {ts * 1e3:.0f} ms, x = {x * 1e3:.2f} mm",
                depth,
                BX,
                J,
                {
                    "t_s": ts,
                    "x_m": x,
                    "phi_coil_Wb": phi_coil,
                    "phi_armature_Wb": phi_arm,
                    "armature_over_coil": phi_arm / phi_coil if phi_coil else float("nan"),
                    "BX_surface_T": float(BX[0]),
                    "BX_mid_T": float(BX[mid]),
                    "BX_surface_over_mid": abs(BX[0]) / abs(BX[mid]) if BX[mid] else float("nan"),
                    "J_eddy_max_A_m2": float(np.max(abs(J))),
                },
            )
        )
    return out


def compute(fast: bool = False) -> FigureData:
    fr = _fem.separation("solid", fast, ("solver.snapshot_interval=0.004",))
    curves, notes = [], {}
    for label, depth, BX, J, nt in profiles(fr):
        curves.append(Curve(label, depth, {"B_X": BX, "J_eddy": J}))
        notes.update({f"{label}: {k}": v for k, v in nt.items()})
    return FigureData(
        FIGURE,
        TITLE,
        "depth",
        "depth below the armature's pole-side surface (mm)",
        curves,
        [
            Panel("B_X", "B_X in the armature (T)", xscale=1e3),
            Panel("J_eddy", "J_eddy (MA/m^2)", scale=1e-6, xscale=1e3),
        ],
        notes,
    )
