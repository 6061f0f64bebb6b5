"""selfsense.arm: redundant planar arms, Jacobian-transpose control and the
minimally-attended regulator (thesis chapters 2-4).

The library takes plain Python values and never imports :mod:`cosim`; it raises
:class:`~arm.errors.ArmError` (a ``ValueError``) for bad parameters.
"""

from .dynamics import PlanarArm
from .errors import ArmError, ArmParameterError, DivergenceError, ReachError, SingularityError
from .simulate import Trajectory, simulate

__all__ = [
    "PlanarArm",
    "Trajectory",
    "simulate",
    "ArmError",
    "ArmParameterError",
    "DivergenceError",
    "ReachError",
    "SingularityError",
]
