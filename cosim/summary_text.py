"""Plain-text printing of a run's summary and events."""

from __future__ import annotations

from .output import SUMMARY_UNITS

__all__ = ["print_summary", "format_value", "interrupted_exit"]


def format_value(key: str, v) -> str:
    """``v`` with its unit, in engineering-friendly units (ms, mm, mA)."""
    if v is None:
        return "-"
    unit = SUMMARY_UNITS.get(key, "")
    if isinstance(v, bool) or unit in ("-", ""):
        return str(v)
    scale = {"s": (1e3, "ms"), "m": (1e3, "mm"), "A": (1e3, "mA")}.get(unit)
    if scale:
        return f"{v * scale[0]:.4g} {scale[1]}"
    return f"{v:.4g} {unit}"


def print_summary(summary: dict, events=()) -> None:
    """Print events (time, what) and the summary figures, one per line."""
    for t, what in events:
        print(f"  t = {t * 1e3:9.3f} ms  {what}")
    for k, v in summary.items():
        if k in SUMMARY_UNITS:
            print(f"  {k:<20} {format_value(k, v)}")


def interrupted_exit(summary: dict) -> int:
    """Exit code of a finished run: 130 after saying where Ctrl-C stopped it (its files
    hold the part done), else 0."""
    if summary.get("interrupted"):
        print(f"selfsense: interrupted at t = {summary['t_end']:.6g} s; the files hold the part done")
        return 130
    return 0
