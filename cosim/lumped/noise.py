"""Counter-based Gaussian noise: sample k of seed s is the same number in C and Python.

SplitMix64 of (seed, counter) gives two uniforms, Box-Muller turns them into a standard
normal. The C twin is ``fmus/runtime/noise.c``; both are checked against the shared
vectors in ``tests/data/noise_vectors.csv``. See ``docs/lumped-model.md``.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["splitmix64", "uniform", "normal", "normals"]

_MASK = (1 << 64) - 1


def splitmix64(z: int) -> int:
    """One SplitMix64 output for the 64-bit input ``z`` (wrapping arithmetic).

    Parameters
    ----------
    z : int
        The input, taken modulo 2^64.
    """
    z = (z + 0x9E3779B97F4A7C15) & _MASK
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK
    return z ^ (z >> 31)


def uniform(seed: int, k: int, j: int) -> float:
    """Uniform number in the open interval (0, 1) for seed, sample ``k``, stream ``j``.

    Parameters
    ----------
    seed : int
        Noise seed (64-bit).
    k : int
        Sample index.
    j : int
        Stream index (the two uniforms of one Box-Muller pair use 0 and 1).
    """
    seed, k, j = int(seed), int(k), int(j)  # numpy integers would overflow in 2k + j
    z = splitmix64(splitmix64(seed & _MASK) ^ ((2 * k + j) & _MASK))
    return ((z >> 11) + 0.5) * 2.0**-53


def normal(seed: int, k: int) -> float:
    """Standard normal sample ``k`` of ``seed`` (Box-Muller of two uniforms).

    Parameters
    ----------
    seed : int
        Noise seed (64-bit).
    k : int
        Sample index.

    Examples
    --------
    >>> normal(1, 0) == normal(1, 0)
    True
    """
    u1, u2 = uniform(seed, k, 0), uniform(seed, k, 1)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


def normals(seed: int, k0: int, n: int) -> np.ndarray:
    """Samples ``k0 .. k0 + n - 1`` of ``seed`` as an array.

    Parameters
    ----------
    seed : int
        Noise seed (64-bit).
    k0 : int
        First sample index.
    n : int
        Number of samples.
    """
    return np.array([normal(seed, k) for k in range(k0, k0 + n)])
