"""The eddy-displacement as a curve of time: the thesis's own form (5.44), x_eddy(t) replayed.

``coil.eddy = "curve"`` (docs/lumped-model.md, "Eddy-displacement curve"): instead of eddy
cells, a table ``x_eddy(t)`` (e.g. the FEM's extraction 5.43 of a run) adds the series
reluctance ``R_eddy(t) = x_eddy(t) / (mu0 A_eq)`` to the gap-plus-armature branch, where the
cells' MMF sits: ``N i = N i_s(N phi, x) + R_eddy(t) phi``. For the analytic law that is
5.44, ``R = (l + x0 + x + x_eddy(t)) / (mu0 A_eq)``. Linear between the samples, held at
the ends; time from the start of the run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["EddyCurve", "load_eddy_curve"]


@dataclass(frozen=True)
class EddyCurve:
    """An eddy-displacement curve ``x_eddy(t)``.

    Parameters
    ----------
    t : ndarray
        Times from the start of the run, s, strictly increasing (at least 2).
    x_eddy : ndarray
        Eddy-displacement at ``t``, m.

    Examples
    --------
    >>> c = EddyCurve(np.array([0.0, 1e-3]), np.array([0.0, 2e-6]))
    >>> float(c.value(5e-4)), float(c.slope(5e-4)), float(c.value(1.0)), float(c.slope(1.0))
    (1e-06, 0.002, 2e-06, 0.0)
    """

    t: np.ndarray
    x_eddy: np.ndarray

    def __post_init__(self):
        t, x = np.asarray(self.t, float), np.asarray(self.x_eddy, float)
        if t.ndim != 1 or t.shape != x.shape or t.size < 2:
            raise ValueError(f"a curve of at least 2 (time, x_eddy) pairs (got shapes {t.shape}, {x.shape})")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x))):
            raise ValueError("finite times and eddy-displacements")
        if not np.all(np.diff(t) > 0):
            j = int(np.argmin(np.diff(t) > 0)) + 1
            raise ValueError(f"increasing time (sample {j} has time {t[j]:g} after {t[j - 1]:g})")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "x_eddy", x)

    def value(self, t: float) -> float:
        """``x_eddy(t)``, m: linear between the samples, held at the ends.

        Parameters
        ----------
        t : float
            Time from the start of the run, s.
        """
        return float(np.interp(t, self.t, self.x_eddy))

    def slope(self, t: float) -> float:
        """``d x_eddy / dt`` (m/s) of the interpolant: the slope of the sample interval
        holding ``t`` (the right one at a sample), 0 outside the curve.

        Parameters
        ----------
        t : float
            Time from the start of the run, s.
        """
        tt = self.t
        if t < tt[0] or t >= tt[-1]:
            return 0.0
        j = int(np.searchsorted(tt, t, side="right")) - 1
        return float((self.x_eddy[j + 1] - self.x_eddy[j]) / (tt[j + 1] - tt[j]))

    def knots(self, t0: float, t1: float) -> list[float]:
        """The sample times strictly inside ``(t0, t1)``, s (where the slope jumps).

        Parameters
        ----------
        t0, t1 : float
            Interval, s.
        """
        return [float(v) for v in self.t if t0 < v < t1]


def load_eddy_curve(path: str | Path) -> EddyCurve:
    """Read a curve CSV: a header naming ``time`` and ``x_eddy`` columns (others ignored,
    e.g. a FEM ``results.csv``), then numbers; ``#`` lines and blank lines skipped.

    Parameters
    ----------
    path : str or Path
        CSV file (s, m).

    Raises
    ------
    OSError
        The file cannot be read.
    ValueError
        No ``time``/``x_eddy`` columns, a row that is not numbers, fewer than 2 rows,
        time not increasing.
    """
    with open(path, encoding="utf-8-sig") as fh:
        lines = [ln for ln in fh.read().splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    head = [c.strip() for c in lines[0].split(",")] if lines else []
    if "time" not in head or "x_eddy" not in head:
        raise ValueError(f"a header with the columns 'time' and 'x_eddy' (found {','.join(head)!r})")
    jt, jx = head.index("time"), head.index("x_eddy")
    t, x = [], []
    for row, line in enumerate(lines[1:], start=2):
        cells = line.split(",")
        try:
            t.append(float(cells[jt]))
            x.append(float(cells[jx]))
        except (ValueError, IndexError):
            raise ValueError(
                f"numbers in the time and x_eddy columns of data row {row - 1} (found {line!r})"
            ) from None
        if not (math.isfinite(t[-1]) and math.isfinite(x[-1])):
            raise ValueError(f"finite numbers on data row {row - 1} (found {line!r})")
    return EddyCurve(np.array(t), np.array(x))
