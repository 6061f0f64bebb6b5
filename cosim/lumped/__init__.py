"""The lumped lock model: a library of its own (it imports nothing else from ``cosim``).

Modules: :mod:`~cosim.lumped.constants` (MU0, G), :mod:`~cosim.lumped.coil` (the lumped
coil and its magnetic law), :mod:`~cosim.lumped.eddy_cells` (Foster eddy cells),
:mod:`~cosim.lumped.reference` (the whole lock as one monolithic stiff ODE with events:
the FMUs' oracle), :mod:`~cosim.lumped.detector` (the sampled GLR / threshold detector),
:mod:`~cosim.lumped.noise` (counter-based Gaussian noise shared with the C FMUs),
:mod:`~cosim.lumped.loads` (external forces, the UL 1034 ram),
:mod:`~cosim.lumped.energy` (the energy report), :mod:`~cosim.lumped.eddy_estimate` (a
slab estimate of the eddy cells) and :mod:`~cosim.lumped.fit` (the eddy-cell fit to a
held-armature transient). Equations: ``docs/lumped-model.md``.

The application (``cosim`` outside this package: command line, scenario files, results,
the co-simulation master) calls this library with plain values; never the reverse.
"""
