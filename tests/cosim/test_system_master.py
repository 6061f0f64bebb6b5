"""The master is generic: any FMU set described by a :class:`cosim.system.System`
(instances, connections, orders) runs through :func:`cosim.master.run_system`, and the
lock is one such description."""

import numpy as np
import pytest

from cosim.fmu_system import lock_system
from cosim.master import cosimulate, fmu_paths, grid, run_system
from cosim.scenario import load_scenario
from cosim.system import Connection, System
from cosim.thesis_data import DATA

#: no activation and no detector: the circuit's drive stays V_sup through Z_x
QUIET = [
    "circuit.activation=none",
    "detector.method=none",
    "load.kind=step",
    "load.F=70",
    "load.t_start=0.01",
    "run.stop_time=0.04",
]


@pytest.mark.parametrize("coupling", ["jacobi", "gauss-seidel"])
def test_two_fmu_system_equals_the_lock_when_the_circuit_is_constant(fmu_dir, coupling):
    """A load and a coil alone, the coil's drive inputs set to the stand-by values, give
    the coil columns of the full four-FMU lock bit for bit: the circuit's outputs are
    constant there, so the two systems feed the coil the same inputs."""
    sc = load_scenario(DATA / "scenarios" / "lab_weights.toml", QUIET + [f"cosim.coupling={coupling}"])
    full = cosimulate(sc, fmu_dir)
    lock = lock_system(sc)
    coil_params = dict(lock.params["coil"], V_th=sc["circuit"]["V_sup"], R_th=sc["circuit"]["Z_x"])
    two = System(
        instances=("load", "coil"),
        params={"load": lock.params["load"], "coil": coil_params},
        connections=(Connection(("load", "F_ex"), ("coil", "F_ex"), derivatives=2),),
        record={"coil": ("i", "x", "V_sens", "psi")},
        propagation=("coil",),
        gauss_seidel=("coil", "load"),
        track_max=(("coil", "x"),),
    )
    H, n, every = grid(sc)
    paths = fmu_paths(fmu_dir)
    r = run_system(two, {k: paths[k] for k in two.instances}, H, n, every, coupling)
    assert full.summary["x_max"] > 1e-4  # the armature did move
    for q in ("i", "x", "V_sens", "psi"):
        np.testing.assert_array_equal(r.columns[f"coil.{q}"], full.columns[f"coil.{q}"])
    assert r.maxima[("coil", "x")] == full.summary["x_max"]


def test_connection_order_does_not_matter(fmu_dir):
    """Propagation follows the system's data: the same connections listed in reverse
    order give the same run (Jacobi), bit for bit."""
    sc = load_scenario(
        DATA / "scenarios" / "ul1034_35in.toml", ["run.stop_time=0.03", "cosim.coupling=jacobi"]
    )
    lock = lock_system(sc)
    flipped = System(
        lock.instances,
        lock.params,
        lock.connections[::-1],
        lock.record,
        lock.propagation,
        lock.gauss_seidel,
        lock.retake,
        lock.track_max,
    )
    H, n, every = grid(sc)
    a = run_system(lock, fmu_paths(fmu_dir), H, n, every, "jacobi")
    b = run_system(flipped, fmu_paths(fmu_dir), H, n, every, "jacobi")
    assert a.columns.keys() == b.columns.keys()
    for k in a.columns:
        np.testing.assert_array_equal(a.columns[k], b.columns[k])


def test_unknown_coupling_is_refused(fmu_dir):
    sc = load_scenario(DATA / "scenarios" / "lab_weights.toml", ["run.stop_time=0.001"])
    H, n, every = grid(sc)
    with pytest.raises(ValueError, match="coupling"):
        run_system(lock_system(sc), fmu_paths(fmu_dir), H, n, every, "newton")
