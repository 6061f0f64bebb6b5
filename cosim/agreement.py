"""Agreement of two runs of one scenario (co-simulation against the reference).

A signal with jumps (``V_sens`` when the circuit switches) cannot be compared point by
point when the switching instants differ by a communication step; as FMPy's own
validation does, the comparison uses a tolerance band: at each time ``t`` the tested
value must lie within the range of the reference over ``[t - tau, t + tau]``, widened by
the tolerance. With ``tau = 0`` it is the plain pointwise error.
"""

from __future__ import annotations

import numpy as np

__all__ = ["band_error", "relative_band_error"]


def band_error(t, ref, test, tau: float) -> np.ndarray:
    """Distance (same unit as the signal) of ``test`` from the band of ``ref``.

    Parameters
    ----------
    t : array_like
        Common time points, s (increasing).
    ref, test : array_like
        The reference and the tested signal at ``t``.
    tau : float
        Half-width of the time window, s.

    Examples
    --------
    >>> t = np.arange(5.0)
    >>> band_error(t, [0, 0, 1, 1, 1], [0, 0, 0, 1, 1], tau=1.0).tolist()   # a jump one step late
    [0.0, 0.0, 0.0, 0.0, 0.0]
    >>> band_error(t, [0, 0, 1, 1, 1], [0, 0, 0, 1, 1], tau=0.0).tolist()
    [0.0, 0.0, 1.0, 0.0, 0.0]
    """
    t, ref, test = (np.asarray(a, dtype=float) for a in (t, ref, test))
    lo_i = np.searchsorted(t, t - tau - 1e-12, side="left")
    hi_i = np.searchsorted(t, t + tau + 1e-12, side="right")
    err = np.empty(t.size)
    for j in range(t.size):
        seg = ref[lo_i[j] : hi_i[j]]
        lo, hi = seg.min(), seg.max()
        err[j] = max(lo - test[j], test[j] - hi, 0.0)
    return err


def relative_band_error(t, ref, test, tau: float) -> float:
    """Largest :func:`band_error` as a fraction of the reference's range (max - min)."""
    ref = np.asarray(ref, dtype=float)
    rng = float(np.nanmax(ref) - np.nanmin(ref))
    e = float(np.max(band_error(t, ref, test, tau)))
    return e / rng if rng > 0 else e
