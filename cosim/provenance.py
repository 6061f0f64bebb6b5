"""What made a run: the command, the checked scenario's hash, the package version and
the wall time (``summary.json``)."""

from __future__ import annotations

import hashlib
import json
import sys
from importlib import metadata

__all__ = ["version", "scenario_hash", "provenance"]


def version() -> str:
    """The installed ``selfsense`` version (``"unknown"`` outside an installed tree)."""
    try:
        return metadata.version("selfsense")
    except metadata.PackageNotFoundError:
        return "unknown"


def scenario_hash(sc: dict) -> str:
    """SHA-256 of the checked scenario (every key with its value, defaults and ``--set``
    overrides included), so two runs of the same inputs carry the same hash.

    Examples
    --------
    >>> scenario_hash({"run": {"seed": 1}}) == scenario_hash({"run": {"seed": 1}})
    True
    """
    text = json.dumps(sc, sort_keys=True, default=str, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def provenance(sc: dict, wall_time_s: float, argv: list[str] | None = None) -> dict:
    """The ``summary.json`` keys ``command``, ``scenario_hash``, ``version`` and
    ``wall_time_s`` (s) of a run.

    Parameters
    ----------
    sc : dict
        The checked scenario.
    wall_time_s : float
        Wall-clock time of the run, s.
    argv : list of str, optional
        The command line (default ``sys.argv``).
    """
    args = sys.argv if argv is None else argv
    return {
        "command": " ".join(["selfsense", *map(str, args[1:])]),
        "scenario_hash": scenario_hash(sc),
        "version": version(),
        "wall_time_s": wall_time_s,
    }
