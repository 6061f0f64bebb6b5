"""An estimate of ``selfsense reproduce``'s time before it starts: the wall time of every
figure measured in one stored ``reproduce all`` run (``data/figures/wall_times.json``,
fast and full), scaled by this machine's speed now against that run's.

The speed is a probe timed both here and when the table was stored: a small time loop of
numpy operations on small arrays (the arm and lumped-lock figures' kind of work) and a
sparse LU factorisation and solve of a 2-D Laplacian (the FEM figures' kind), the median
of three. Figures of one process share cached runs (the separation runs of Figs 5.9-5.13,
:mod:`cosim.gallery.fem`), so a figure's stored time is its share in the order of
``reproduce all``; a subset that starts at a later figure of such a group costs more than
its stored share. ``selfsense reproduce`` writes the times of its own run to
``<out>/wall_times.json``; ``python -m cosim.figure_times OUT [OUT ...]`` stores them.
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

__all__ = ["STORED", "probe_seconds", "estimate", "estimate_line", "store"]

#: the stored per-figure wall times (s) of one ``reproduce all`` run per mode, with its probe
STORED = Path(__file__).resolve().parents[1] / "data" / "figures" / "wall_times.json"


def _probe_once() -> float:
    from scipy.sparse import diags, identity, kron
    from scipy.sparse.linalg import splu

    t0 = time.perf_counter()
    y, v = np.zeros(12), np.ones(12)
    for _ in range(3000):  # a small explicit time loop, python- and call-bound
        y = y + 1e-3 * v
        v = v - 1e-3 * np.sin(y)
    n = 90
    d = diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n, n))
    A = (kron(d, identity(n)) + kron(identity(n), d)).tocsc()
    splu(A).solve(np.ones(n * n))
    return time.perf_counter() - t0


def probe_seconds() -> float:
    """The probe's time on this machine now (s): the median of three runs."""
    return statistics.median(_probe_once() for _ in range(3))


def _table(mode: str, path: Path = STORED) -> dict:
    doc = json.loads(Path(path).read_text()) if Path(path).is_file() else {}
    return doc.get(mode, {"probe_s": float("nan"), "figures": {}})


def estimate(figures, fast: bool, probe: float | None = None, path: Path = STORED) -> tuple[float, int]:
    """``(seconds, missing)``: the estimated wall time of reproducing ``figures`` and how
    many of them have no stored time (counted at the median of the stored ones).

    Parameters
    ----------
    figures : sequence of str
        Figure numbers (``"5.13"``) or extras' names.
    fast : bool
        ``--fast``.
    probe : float, optional
        The probe's time now (s); measured when omitted.
    path : Path
        The stored table.
    """
    tab = _table("fast" if fast else "full", path)
    stored = tab["figures"]
    if not stored:
        return float("nan"), len(figures)
    typical = statistics.median(stored.values())
    total = sum(stored.get(f, typical) for f in figures)
    scale = (probe_seconds() if probe is None else probe) / tab["probe_s"]
    return total * scale, sum(f not in stored for f in figures)


def estimate_line(figures, fast: bool, probe: float) -> str:
    """One line for stderr: the number of figures and their estimated time.

    Parameters
    ----------
    figures : sequence of str
        Figure numbers.
    fast : bool
        ``--fast``.
    probe : float
        The probe's time now (s, :func:`probe_seconds`).
    """
    seconds, missing = estimate(figures, fast, probe)
    mode, n = "fast" if fast else "full", len(figures)
    if seconds != seconds:  # NaN: no table of this mode
        return f"reproduce: {n} figures ({mode}); no stored wall times of this mode to estimate from"
    extra = f", {missing} without a stored time counted at the median" if missing else ""
    return (
        f"reproduce: {n} figure{'s' if n != 1 else ''} ({mode}); about {seconds:.2g} s (the stored "
        f"wall times of each figure x this machine's speed, probe {probe * 1e3:.0f} ms{extra})"
    )


def store(runs, path: Path = STORED) -> Path:
    """Store the times of ``reproduce`` runs (their ``wall_times.json``) as the table of
    their mode, replacing it; several runs of one mode (figures split over processes)
    are joined, each later run's times scaled to the first's probe.

    Parameters
    ----------
    runs : sequence of Path
        Each run's ``wall_times.json`` or its folder.
    path : Path
        The stored table to update.
    """
    doc = json.loads(path.read_text()) if path.is_file() else {}
    fresh: dict[str, dict] = {}
    for run in map(Path, runs):
        new = json.loads((run / "wall_times.json" if run.is_dir() else run).read_text())
        entry = fresh.setdefault(new["mode"], {"probe_s": new["probe_s"], "figures": {}, "command": []})
        scale = entry["probe_s"] / new["probe_s"]
        entry["figures"].update({k: v * scale for k, v in new["figures"].items()})
        entry["command"].append(new["command"])
    for mode, entry in fresh.items():
        doc[mode] = dict(entry, command="; ".join(entry["command"]))
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=1, sort_keys=True) + "\n")
    return path


if __name__ == "__main__":
    print(store(sys.argv[1:]))
