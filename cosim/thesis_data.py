"""The thesis's parameter tables (``data/thesis/*.toml``) and scenarios built from them.

Each table file holds ``source``, ``title`` and one table per parameter with ``value``,
``unit`` and ``doc``. Figures and shipped cases read their numbers from here.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

from .scenario import SCENARIO_SPEC, cell_flux_default, check_scenario
from .schema import check, load_file

__all__ = ["DATA", "table", "values", "scenario"]

DATA = Path(__file__).resolve().parents[1] / "data"


@cache
def table(name: str) -> dict:
    """The parsed table ``data/thesis/<name>.toml`` (e.g. ``"table_5_1"``)."""
    return load_file(DATA / "thesis" / f"{name}.toml")


def values(name: str) -> dict[str, object]:
    """Parameter name -> value of a table (units as stated in the file)."""
    return {k: v["value"] for k, v in table(name).items() if isinstance(v, dict)}


def scenario(where: str, **sections: dict) -> dict:
    """A checked scenario from section dicts, e.g. ``scenario("Fig 5.6", coil={...})``;
    unspecified keys take the :data:`~cosim.scenario.SCENARIO_SPEC` defaults."""
    sc = check(sections, SCENARIO_SPEC, where)
    if "cell_flux" not in sections.get("coil", {}):  # the calibration's [eddy] cell_flux
        sc["coil"]["cell_flux"] = cell_flux_default(sc["coil"])
    return check_scenario(sc, where)
