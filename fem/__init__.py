"""selfsense.fem: 2-D transient magnetodiffusion of the E-core lock (scikit-fem).

Modules, one concept each: :mod:`~fem.geometry` (parametric half model),
:mod:`~fem.mesh` (tagged tensor mesh, skin-depth check, meshio export),
:mod:`~fem.materials` (linear and B-H materials, lamination), :mod:`~fem.assembly`
(forms and the assembled problem), :mod:`~fem.build` (parameters -> problem),
:mod:`~fem.statics` (L, co-energy, force), :mod:`~fem.timestep` (implicit Euler / BDF2,
Newton), :mod:`~fem.timeloop` (the time loops' records, progress and Ctrl-C),
:mod:`~fem.transient` (field-circuit coupling, armature fixed), :mod:`~fem.adaptive`
(error-controlled steps), :mod:`~fem.motion` (gap band and Schur solver),
:mod:`~fem.dynamics` (moving armature), :mod:`~fem.dynamics_bh` (moving, B-H),
:mod:`~fem.activation` (capacitor and inductor activation, armature fixed),
:mod:`~fem.moving_drive` (the same circuits in the moving step),
:mod:`~fem.band_chord` (the moving B-H step's frozen-tangent Newton), :mod:`~fem.iron` (numpy assembly
of the B-H regions),
:mod:`~fem.extraction` (eddy variables of eqs 5.36-5.45), :mod:`~fem.tables` (static
tables psi(x, i), W'(x, i), f_m(x, i) as data), :mod:`~fem.slab` (1-D
diffusion oracle), :mod:`~fem.fields` (XDMF/VTU and flux-line plots).

This package never imports :mod:`cosim`.
"""

__all__ = [
    "errors",
    "geometry",
    "mesh",
    "materials",
    "assembly",
    "build",
    "statics",
    "timestep",
    "timeloop",
    "transient",
    "adaptive",
    "motion",
    "dynamics",
    "dynamics_bh",
    "activation",
    "moving_drive",
    "band_chord",
    "iron",
    "extraction",
    "tables",
    "slab",
    "fields",
]
