"""Timing helper shared by the benchmark scripts (run them as ``python benchmarks/X.py``)."""

import time

__all__ = ["best_of"]


def best_of(fn, repeat=5):
    """Smallest wall time of ``repeat`` calls of ``fn()``, s (the least disturbed run)."""
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best
