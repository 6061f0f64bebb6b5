"""Command-line arguments shared by the commands that run a scenario."""

from __future__ import annotations

__all__ = ["add_scenario_args"]


def add_scenario_args(p, out_default: str, example: str) -> None:
    """``SCENARIO``, ``--out``, repeatable ``--set KEY=VALUE`` and ``--no-plot``."""
    p.add_argument("scenario", help="scenario TOML file")
    p.add_argument("--out", default=None, help=f"output folder (default {out_default}/<name>)")
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help=f"override a scenario key, e.g. --set {example} (repeatable)",
    )
    p.add_argument("--no-plot", action="store_true", help="skip the PNG")
