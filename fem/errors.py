"""Exception types of the FEM library (the ``cosim`` layer turns them into user errors)."""

from __future__ import annotations

__all__ = ["FemError", "GeometryError", "MeshError", "MaterialError"]


class FemError(ValueError):
    """Base class: a bad input to the FEM library; the message says what to change.

    Parameters
    ----------
    message : str
        What is wrong and what to change (one line).
    key : str, optional
        The input that is wrong, e.g. ``"mesh.h_air"``.
    value : object, optional
        Its offending value.
    """

    def __init__(self, message: str, key: str | None = None, value: object = None):
        self.key, self.value = key, value
        super().__init__(message)


class GeometryError(FemError):
    """Overlapping parts, zero or negative dimensions, parts outside the air box."""


class MeshError(FemError):
    """A mesh that cannot resolve the problem (e.g. coarser than the skin depth)."""


class MaterialError(FemError):
    """An unknown material, a non-physical value or a non-monotone B-H curve."""
