"""Commented TOML templates written from a schema (``selfsense new``).

Every key of every section appears with its default, preceded by a comment line giving
its meaning and what is allowed (unit and range), so a template loads back unchanged
and documents itself.
"""

from __future__ import annotations

import json
from collections.abc import Mapping

from .schema import REQUIRED, Key

__all__ = ["toml_value", "template"]


def toml_value(v) -> str:
    """A Python default as a TOML value.

    Examples
    --------
    >>> toml_value(True), toml_value(0.5), toml_value("none"), toml_value([1.0, 2.0])
    ('true', '0.5', '"none"', '[1.0, 2.0]')
    """
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + "}"
    return repr(v)


def template(
    spec: Mapping[str, Mapping[str, Key]], title: str, skip: tuple[str, ...] = (), extra: str = ""
) -> str:
    """The commented template of ``spec``.

    Parameters
    ----------
    spec : mapping
        Section -> key -> :class:`~cosim.schema.Key`.
    title : str
        First comment line.
    skip : tuple of str
        Sections to leave out.
    extra : str
        Text appended at the end (e.g. a sweep's ``[parameters]``).

    Returns
    -------
    str
        TOML text; required keys are written commented out with a placeholder.
    """
    lines = [f"# {title}", "# Every key is shown with its default; delete what you do not change.", ""]
    for sec, keys in spec.items():
        if sec in skip or not keys:
            continue
        lines.append(f"[{sec}]")
        for name, key in keys.items():
            doc = f"{key.doc}; " if key.doc else ""
            lines.append(f"# {doc}{key.allowed()}")
            if key.default is REQUIRED:
                lines.append(f"# {name} = ...   (required)")
            elif key.kind == "path" and not key.default:
                lines.append(f'# {name} = "FILE"   (none by default)')
            else:
                lines.append(f"{name} = {toml_value(key.default)}")
        lines.append("")
    return "\n".join(lines) + extra
