"""Exception types of :mod:`arm` (plain ``ValueError`` subclasses; no application layer)."""

from __future__ import annotations

__all__ = ["ArmError", "ArmParameterError", "ReachError", "SingularityError", "DivergenceError"]


class ArmError(ValueError):
    """Base class of every error raised by :mod:`arm`."""


class ArmParameterError(ArmError):
    """A parameter of the arm or of a controller is not allowed (e.g. a zero link
    length, a negative mass, a list of the wrong length)."""


class ReachError(ArmError):
    """A target lies outside the workspace of the arm."""


class SingularityError(ArmError):
    """A configuration is kinematically singular where a regular one is required."""


class DivergenceError(ArmError):
    """A simulation left the physically meaningful range (non-finite state, runaway
    speed) instead of converging."""
