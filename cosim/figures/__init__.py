"""Reproduced thesis figures: one module per figure, ``fig_<chapter>_<nn>.py``.

Each module defines ``FIGURE`` (e.g. ``"5.4"``), ``TITLE`` and
``compute(fast=False) -> cosim.gallery.figure.FigureData``. ``fast=True`` asks for a coarser,
quicker computation of the same curves (used by the CI test suite).
"""

from __future__ import annotations

import importlib
import pkgutil

__all__ = ["available", "get"]


def available() -> dict[str, str]:
    """Map figure number (``"5.4"``) to module name, for every figure module present."""
    out = {}
    for info in pkgutil.iter_modules(__path__):
        if info.name.startswith("fig_"):
            parts = info.name[4:].split("_")
            if len(parts) == 2 and all(p.isdigit() for p in parts):
                out[f"{int(parts[0])}.{int(parts[1])}"] = f"{__name__}.{info.name}"
    return dict(sorted(out.items(), key=lambda kv: tuple(int(p) for p in kv[0].split("."))))


def get(figure: str):
    """Import and return the module of a figure number such as ``"5.13"``."""
    mods = available()
    if figure not in mods:
        from ..errors import UserError

        raise UserError(f"figure {figure!r} is not reproducible; available: " + ", ".join(mods))
    return importlib.import_module(mods[figure])
