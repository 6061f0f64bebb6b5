"""Writing result files atomically: ``results.csv``, ``summary.json`` and plots.

Every file is written to a temporary name in the same folder and renamed when complete,
so an interrupted run never leaves a half-written file under the final name.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

import numpy as np

__all__ = ["current_umask", "atomic_path", "write_results", "write_summary", "read_results", "save_figure"]


def current_umask() -> int:
    """The process's file-creation mask (read without changing it)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` on success.

    On an exception (including ``KeyboardInterrupt``) the temporary file is removed and
    ``path`` is left as it was.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix="." + path.name + ".", suffix=".part", dir=path.parent)
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~current_umask())  # mkstemp makes 0600; give the usual file mode
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_results(
    path: str | os.PathLike,
    time,
    columns: Mapping[str, np.ndarray],
    export: Sequence[str] = (),
    metadata: bool = True,
) -> Path:
    """Write ``results.csv``: first column ``time`` (s), then one column per variable;
    beside it ``results.csv-metadata.json``, the columns' units (:mod:`cosim.units`), and
    the same table in each format of ``export`` (:mod:`cosim.export`).

    Parameters
    ----------
    path : path-like
        Target file (usually ``OUT/results.csv``).
    time : array_like, shape (n,)
        Time points, s.
    columns : mapping of str to array_like, each shape (n,)
        Recorded variables in SI units, in the order given.
    export : sequence of str
        Further formats: ``"h5"`` (``results.h5``, needs h5py) and ``"mat"``
        (``results.mat``, MATLAB 5).
    metadata : bool
        Write the units file beside the table (stored data curves: their units are
        documented with the data).
    """
    time = np.asarray(time, dtype=float)
    names = list(columns)
    data = [time] + [np.asarray(columns[k], dtype=float).reshape(-1) for k in names]
    for k, col in zip(names, data[1:]):
        if col.shape != time.shape:
            raise ValueError(f"column {k!r} has {col.size} values, time has {time.size}")
    table = np.column_stack(data) if time.size else np.empty((0, len(data)))
    with atomic_path(path) as tmp:
        np.savetxt(tmp, table, delimiter=",", header=",".join(["time"] + names), comments="", fmt="%.10g")
    from .export import export_results
    from .units import column_units, write_units

    units = column_units(["time"] + names)
    if metadata:
        write_units(path, units)
    export_results(path, time, {k: d for k, d in zip(names, data[1:])}, units, export)
    return Path(path)


def read_results(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """Read a ``results.csv`` back into a dict of column name to array."""
    with open(path) as fh:
        header = fh.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, j] for j, name in enumerate(header)}


def _jsonable(v):
    if isinstance(v, Mapping):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def write_summary(path: str | os.PathLike, summary: Mapping) -> Path:
    """Write ``summary.json`` (scalar figures of a run; non-finite numbers become null)."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(_jsonable(summary), indent=2, sort_keys=False) + "\n")
    return Path(path)


def save_figure(fig, path: str | os.PathLike, dpi: int = 120) -> Path:
    """Save a matplotlib figure atomically as PNG and close it."""
    import matplotlib.pyplot as plt

    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return Path(path)
