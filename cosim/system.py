"""A co-simulated system as data: FMU instances, parameters, connections, orders.

The master (:mod:`cosim.master`) knows nothing of any particular system: it reads a
:class:`System` and steps it. A new FMU set (the lock: :func:`cosim.fmu_system.lock_system`;
an arm) is a new :class:`System` value, not new master code.

- ``connections``: output ``(instance, variable)`` to input ``(instance, variable)``.
  A connection may pass the output's time derivatives (``derivatives`` = highest
  order, FMI 2.0 ``fmi2SetRealInputDerivatives``), or hold the value of the
  communication point in Gauss-Seidel coupling (``at_point``: e.g. a charge whose books
  close at the step's start).
- ``propagation``: the order in which the destination instances take their inputs at
  a communication point, so that an output with direct feedthrough is read after the
  inputs it depends on were set.
- ``gauss_seidel``: the stepping order of Gauss-Seidel coupling; an instance takes the
  outputs at ``t + H`` of those stepped before it.
- ``retake``: an optional rule (:class:`Retake`) by which an instance's last step is
  taken again with the new outputs of another (an event that falls on the step just
  done, seen only once its source has stepped).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Mapping

__all__ = ["Connection", "Retake", "System", "Outputs"]

#: instance -> variable -> present value (float), as a rule reads them
Outputs = Mapping[str, Mapping[str, float]]


@dataclass(frozen=True)
class Connection:
    """One output feeding one input.

    Parameters
    ----------
    src, dst : tuple of str
        ``(instance, variable)`` of the output and of the input.
    derivatives : int
        Highest order of the output's derivatives passed along (0: none).
    at_point : bool
        Gauss-Seidel coupling: the input keeps the value of the communication point
        even when its source has stepped already.
    """

    src: tuple[str, str]
    dst: tuple[str, str]
    derivatives: int = 0
    at_point: bool = False


@dataclass(frozen=True)
class Retake:
    """Take ``instance``'s last step again once ``after`` has stepped, when ``due``.

    Parameters
    ----------
    instance : str
        The instance whose step ``[t - H, t]`` is retaken (its state is saved before
        every step while ``armed``).
    after : str
        The instance whose new outputs (at ``t + H``) the retaken step takes.
    watch : dict
        Instance -> variables the rules read.
    armed : callable
        ``armed(outputs) -> bool``: save ``instance``'s state before its next step.
    due : callable
        ``due(outputs, t, H) -> bool``: the saved step must be retaken now.
    """

    instance: str
    after: str
    watch: Mapping[str, tuple[str, ...]]
    armed: Callable[[Outputs], bool]
    due: Callable[[Outputs, float, float], bool]


@dataclass
class System:
    """FMU instances and how they are coupled.

    Parameters
    ----------
    instances : tuple of str
        Instance names, each the name of its FMU (``<name>.fmu``); the Jacobi stepping
        order.
    params : dict
        Instance -> {variable: value} start values (Python bool/int/float/str; the master
        picks the FMI type from the model description).
    connections : tuple of Connection
        The couplings.
    record : dict
        Instance -> recorded variables (``results.csv`` columns ``instance.variable``).
    propagation : tuple of str
        Destination instances in the order they take their inputs.
    gauss_seidel : tuple of str
        Stepping order of Gauss-Seidel coupling.
    retake : Retake, optional
        See :class:`Retake`.
    track_max : tuple
        ``(instance, variable)`` whose maximum over every communication point is kept
        (finer than the output grid).
    """

    instances: tuple[str, ...]
    params: dict[str, dict]
    connections: tuple[Connection, ...]
    record: dict[str, tuple[str, ...]]
    propagation: tuple[str, ...]
    gauss_seidel: tuple[str, ...]
    retake: Retake | None = None
    track_max: tuple[tuple[str, str], ...] = field(default_factory=tuple)

    def inputs_of(self, name: str) -> tuple[Connection, ...]:
        """The connections into instance ``name``."""
        return tuple(c for c in self.connections if c.dst[0] == name)
