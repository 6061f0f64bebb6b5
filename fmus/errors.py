"""Exception types of :mod:`fmus` (the library does not import ``cosim``)."""

from __future__ import annotations

__all__ = ["FmuError", "SpecError", "BuildError"]


class FmuError(ValueError):
    """Base class of the errors raised by :mod:`fmus`."""


class SpecError(FmuError):
    """A model spec (``fmus/models/<name>/model.toml``) is inconsistent.

    Parameters
    ----------
    path : str
        The spec file.
    message : str
        What is wrong, naming the variable and the key.
    """

    def __init__(self, path, message):
        self.path = str(path)
        super().__init__(f"{path}: {message}")


class BuildError(FmuError):
    """Compiling or packaging an FMU failed (the message carries the compiler output)."""
