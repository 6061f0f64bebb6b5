"""A small declarative schema for the TOML input files (scenarios, FEM and arm cases).

A spec maps section names to keys, each a :class:`Key` that states its type, default,
allowed range or choices and unit. :func:`load` reads a file, applies ``--set``
overrides, rejects unknown sections and keys, missing required keys, wrong types,
out-of-range values and missing files with an :class:`~cosim.errors.InputError` whose
message names the file, the key, the value and what is allowed.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .errors import InputError, UserError

__all__ = ["REQUIRED", "Key", "load", "load_file", "check", "parse_override", "spec_markdown"]


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED: Any = _Required()

_KINDS = ("float", "int", "str", "bool", "path", "floats", "table")


@dataclass(frozen=True)
class Key:
    """One key of a spec.

    Parameters
    ----------
    kind : {"float", "int", "str", "bool", "path", "floats", "table"}
        ``float`` accepts integers too; ``path`` is a string resolved against the
        folder of the file that holds it and must name an existing file; ``floats`` is a
        list of numbers; ``table`` a nested TOML table passed through unchecked.
    default : object
        Value when the key is absent; :data:`REQUIRED` makes the key mandatory.
    lo, hi : float, optional
        Bounds of a number (or of every element of ``floats``).
    lo_open, hi_open : bool
        Whether the bounds are strict.
    choices : sequence, optional
        Allowed values of a ``str`` or ``int`` key.
    words : sequence of str, optional
        Strings a number key also accepts (e.g. ``"learn"``).
    unit : str
        Unit, for messages and docs.
    doc : str
        One line of documentation.
    """

    kind: str
    default: Any = REQUIRED
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: Sequence | None = None
    words: Sequence[str] = field(default=())
    unit: str = ""
    doc: str = ""

    def __post_init__(self):
        if self.kind not in _KINDS:
            raise ValueError(f"unknown key kind {self.kind!r}")

    def allowed(self) -> str:
        """Human-readable description of the allowed values."""
        unit = f" ({self.unit})" if self.unit else ""
        if self.choices is not None:
            text = "one of " + ", ".join(repr(c) for c in self.choices)
        elif self.kind in ("float", "int", "floats"):
            what = {"float": "a number", "int": "an integer", "floats": "a list of numbers"}[self.kind]
            parts = []
            if self.lo is not None:
                parts.append(("> " if self.lo_open else ">= ") + f"{self.lo:g}")
            if self.hi is not None:
                parts.append(("< " if self.hi_open else "<= ") + f"{self.hi:g}")
            text = what + (" " + " and ".join(parts) if parts else "") + unit
            unit = ""
        elif self.kind == "path":
            text = "the path of an existing file"
        elif self.kind == "bool":
            text = "true or false"
        elif self.kind == "table":
            text = "a table"
        else:
            text = "a string"
        if self.words:
            text += " or " + " or ".join(repr(w) for w in self.words)
        return text + unit


def _in_range(key: Key, x: float) -> bool:
    if not math.isfinite(x):
        return False
    if key.lo is not None and (x < key.lo or (key.lo_open and x == key.lo)):
        return False
    if key.hi is not None and (x > key.hi or (key.hi_open and x == key.hi)):
        return False
    return True


def _check_value(key: Key, value: Any, where: str, name: str, base: Path | None) -> Any:
    bad = InputError(where, name, value, key.allowed())
    if isinstance(value, str) and value in key.words:
        return value
    kind = key.kind
    if kind == "float":
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise bad
        value = float(value)
        if not _in_range(key, value):
            raise bad
    elif kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise bad
        if not _in_range(key, float(value)):
            raise bad
    elif kind == "floats":
        if not isinstance(value, list) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value
        ):
            raise bad
        value = [float(v) for v in value]
        if not all(_in_range(key, v) for v in value):
            raise bad
    elif kind == "bool":
        if not isinstance(value, bool):
            raise bad
    elif kind in ("str", "path"):
        if not isinstance(value, str):
            raise bad
        if kind == "path":
            p = Path(value)
            if not p.is_absolute() and base is not None:
                p = base / p
            if not p.is_file():
                raise InputError(where, name, value, f"the path of an existing file (no file {p})")
            value = str(p.resolve())  # absolute: an FMU reads it from wherever it runs
    elif kind == "table":
        if not isinstance(value, dict):
            raise bad
    if key.choices is not None and value not in key.choices:
        raise bad
    return value


def check(
    data: Mapping[str, Any], spec: Mapping[str, Mapping[str, Key]], where: str, base: Path | None = None
) -> dict[str, dict[str, Any]]:
    """Check a parsed document against ``spec`` and fill in defaults.

    Parameters
    ----------
    data : mapping
        Parsed TOML (sections of keys).
    spec : mapping
        Section name to key name to :class:`Key`.
    where : str
        File name used in messages.
    base : Path, optional
        Folder against which relative ``path`` keys are resolved.

    Returns
    -------
    dict
        Every section of the spec with every key, checked and completed.
    """
    for sec, body in data.items():
        if sec not in spec:
            raise InputError(where, sec, "[section]", "one of the sections " + ", ".join(spec))
        if not isinstance(body, dict):
            raise InputError(where, sec, body, "a [table] of keys")
        for k in body:
            if k not in spec[sec]:
                raise InputError(where, f"{sec}.{k}", body[k], unknown_key_hint(spec, sec, k))
    out: dict[str, dict[str, Any]] = {}
    for sec, keys in spec.items():
        body = data.get(sec, {})
        out[sec] = {}
        for k, key in keys.items():
            name = f"{sec}.{k}"
            if k in body:
                out[sec][k] = _check_value(key, body[k], where, name, base)
            elif key.default is REQUIRED:
                raise InputError(where, name, None, key.allowed(), missing=True)
            else:
                out[sec][k] = key.default
    return out


def unknown_key_hint(spec: Mapping[str, Mapping[str, Key]], sec: str, key: str) -> str:
    """What to write instead of an unknown ``sec.key``: the closest known keys (and the
    section's keys when it has few), not every key of every section.

    Examples
    --------
    >>> unknown_key_hint({"coil": {"R_c": Key("float", 1.0), "N": Key("float", 1.0)}}, "coil", "Rc")
    'a known key (did you mean coil.R_c?); [coil] has N, R_c'
    """
    import difflib

    if sec not in spec:
        close = difflib.get_close_matches(sec, list(spec), n=1)
        return f"a known section{f' (did you mean [{close[0]}]?)' if close else ''}: " + ", ".join(spec)
    names = list(spec[sec])
    close = difflib.get_close_matches(key, names, n=3, cutoff=0.5)
    close = close or [n for n in names if n.lower() == key.lower()]
    hint = f" (did you mean {' or '.join(f'{sec}.{c}' for c in close)}?)" if close else ""
    listing = (
        f"; [{sec}] has {', '.join(sorted(names))}" if len(names) <= 25 else f"; see the [{sec}] keys in docs"
    )
    return "a known key" + hint + listing


def parse_override(text: str) -> tuple[str, str, Any]:
    """Split ``section.key=value`` into (section, key, value); the value is TOML if it
    parses as TOML, otherwise a plain string.

    Examples
    --------
    >>> parse_override("coil.R_c=54.5")
    ('coil', 'R_c', 54.5)
    >>> parse_override("circuit.activation=direct")
    ('circuit', 'activation', 'direct')
    """
    if "=" not in text or "." not in text.split("=", 1)[0]:
        raise UserError(f"--set {text!r}: expected SECTION.KEY=VALUE, e.g. coil.R_c=54.5")
    lhs, rhs = text.split("=", 1)
    sec, key = lhs.strip().split(".", 1)
    try:
        value = tomllib.loads("v = " + rhs.strip())["v"]
    except tomllib.TOMLDecodeError:
        value = rhs.strip()
    return sec, key, value


def load_file(path: str | Path) -> dict:
    """Parse a TOML file; a missing or malformed file is a :class:`UserError`."""
    path = Path(path)
    if not path.is_file():
        raise UserError(f"{path}: no such file")
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"{path}: not valid TOML: {exc}") from None


def load(
    path: str | Path, spec: Mapping[str, Mapping[str, Key]], overrides: Sequence[str] = ()
) -> dict[str, dict[str, Any]]:
    """Read ``path``, apply ``--set`` overrides and check it against ``spec``.

    A key set by an override is reported as coming from ``--set`` when it is wrong.
    """
    path = Path(path)
    data = load_file(path)
    parsed = [parse_override(o) for o in overrides]
    for sec, key, value in parsed:
        if sec not in spec or key not in spec[sec]:
            raise InputError("--set", f"{sec}.{key}", value, unknown_key_hint(spec, sec, key))
    # check the file alone first (errors name the file), then the overrides (name --set)
    check(data, spec, str(path), base=path.parent)
    for sec, key, value in parsed:
        data.setdefault(sec, {})[key] = _check_value(
            spec[sec][key], value, "--set", f"{sec}.{key}", Path.cwd()
        )
    return check(data, spec, str(path), base=path.parent)


def spec_markdown(spec: Mapping[str, Mapping[str, Key]]) -> str:
    """A Markdown table per section: key, default, allowed values (with unit), meaning."""
    lines = []
    for sec, keys in spec.items():
        lines += [f"### [{sec}]", "", "| key | default | allowed | meaning |", "|---|---|---|---|"]
        for name, key in keys.items():
            default = "required" if key.default is REQUIRED else f"`{key.default!r}`"
            lines.append(f"| `{name}` | {default} | {key.allowed()} | {key.doc} |")
        lines.append("")
    return "\n".join(lines)
