"""A one-line text progress bar on stderr for long runs."""

from __future__ import annotations

import sys
import time

__all__ = ["ProgressBar"]


class ProgressBar:
    """Call with the fraction done (0..1); redraws at most every ``every`` seconds.

    Silent unless ``stream`` is a terminal or ``force`` is set, so logs and pipes stay
    clean. ``close()`` ends the line.
    """

    def __init__(self, label: str, stream=None, every: float = 0.2, force: bool = False, width: int = 30):
        self.label, self.stream, self.every, self.width = label, stream or sys.stderr, every, width
        self.on = force or getattr(self.stream, "isatty", lambda: False)()
        self._t0 = time.monotonic()
        self._last = -1.0
        self._drawn = False

    def __call__(self, frac: float) -> None:
        if not self.on:
            return
        now = time.monotonic()
        if frac < 1.0 and now - self._last < self.every:
            return
        self._last = now
        n = int(round(self.width * min(max(frac, 0.0), 1.0)))
        el = now - self._t0
        eta = el * (1 - frac) / frac if frac > 0 else float("nan")
        self.stream.write(
            f"\r{self.label} [{'#' * n}{'.' * (self.width - n)}] {100 * frac:5.1f}% "
            f"{el:6.1f} s, {eta:5.1f} s left"
        )
        self.stream.flush()
        self._drawn = True

    def close(self) -> None:
        if self.on and self._drawn:
            self.stream.write("\n")
            self.stream.flush()
