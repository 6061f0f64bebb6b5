"""The scenario file format (DESIGN.md), loaded with a strict schema check.

One scenario drives both engines (``selfsense run`` with FMUs, ``selfsense reference``
monolithic). ``SCENARIO_SPEC`` is the contract: section -> key -> :class:`~cosim.schema.Key`.
Add keys freely; rename none. The keys an FMU parameter takes come from the FMU specs
(:func:`cosim.fmu_keys.fmu_keys`: type, unit, range, default, doc); only the
application's own keys and words (``"learn"``) are written here.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .errors import InputError
from .fmu_keys import fmu_keys, max_eddy_cells
from .schema import Key, load, load_file, parse_override

__all__ = [
    "SCENARIO_SPEC",
    "load_scenario",
    "check_scenario",
    "check_table",
    "check_cells",
    "check_eddy_curve",
    "check_armature",
    "DEFAULTS_DOC",
]

INF = math.inf

SCENARIO_SPEC: dict[str, dict[str, Key]] = {
    "meta": {
        "title": Key("str", "", doc="one-line title of the scenario"),
        "description": Key("str", "", doc="free text"),
    },
    "run": {
        "stop_time": Key("float", 0.2, lo=0, lo_open=True, unit="s", doc="end of the run"),
        "output_interval": Key(
            "float", 1e-4, lo=0, lo_open=True, unit="s", doc="spacing of the rows of results.csv"
        ),
        "seed": Key("int", 0, lo=0, hi=2**63 - 1, doc="seed of the detector noise"),
        **fmu_keys("run"),
        "x_fail": Key(
            "float",
            5e-3,
            lo=0,
            lo_open=True,
            unit="m",
            doc="armature opening counted as a break-in (held = false)",
        ),
        "max_rows": Key(
            "int",
            2_000_000,
            lo=1,
            hi=10**9,
            doc="most rows of results.csv a run may make (stop_time / output_interval + 1; "
            "the columns are kept in memory); raise it for a run you mean",
        ),
        "max_steps": Key(
            "int",
            10_000_000,
            lo=1,
            hi=10**10,
            doc="most co-simulation steps a run may take (stop_time / cosim.step); "
            "raise it for a run you mean",
        ),
    },
    "coil": {
        **fmu_keys(
            "coil",
            m=dict(doc="armature mass (the coil FMU's moving mass is m + m_door)"),
            cell_flux=dict(
                doc="the flux the eddy cells follow: the coil's (leakage included) or the armature's "
                "(a coil.table with the psi_a column); default: the calibration's [eddy] cell_flux"
            ),
        ),
        "m_door": Key(
            "float",
            0.0,
            lo=0,
            unit="kg",
            doc="effective mass of the door moving with the armature (moving mass m + m_door)",
        ),
        "eddy": Key(
            "str",
            "none",
            choices=("none", "calibration", "curve"),
            doc="lumped eddy cells from a calibration file, or the eddy-displacement curve "
            "x_eddy(t) of coil.eddy_curve replayed (5.44)",
        ),
        "calibration": Key("path", "", doc="calibration TOML with [eddy] R_e, G_e lists"),
        "eddy_curve": Key(
            "path",
            "",
            doc="CSV with the columns time, x_eddy (s from the run start, m; e.g. a FEM "
            "results.csv) when coil.eddy = 'curve': linear, held at the ends",
        ),
        "model": Key(
            "str",
            "analytic",
            choices=("analytic", "table"),
            doc="static magnetic law: analytic reluctance (l + x0 + x)/(mu0 A_eq), or "
            "the FEM table psi(x, i) of coil.table (leakage, fringing, saturation)",
        ),
        "table": Key("path", "", doc="FEM static table CSV (selfsense fem tables) when coil.model = 'table'"),
    },
    "circuit": {
        **fmu_keys("circuit"),
        "t_trigger": Key(
            "float",
            "none",
            lo=0,
            words=("none",),
            unit="s",
            doc="start activation at this time whatever the detector says",
        ),
        "i_n": Key(
            "float",
            0.22,
            lo=0,
            lo_open=True,
            unit="A",
            doc="nominal current of the lock (Table 6.1), the level of the ramp metric t_ramp_i_n",
        ),
    },
    "detector": {
        **fmu_keys(
            "detector",
            theta0=dict(
                default="learn",
                words=("learn",),
                doc="stand-by mean of V_sens ('learn': mean of the first n_learn samples)",
            ),
            sigma=dict(
                default="learn",
                words=("learn",),
                doc="std of V_sens assumed by the GLR ('learn': std (ddof = 1) of the first n_learn samples)",
            ),
        ),
    },
    "load": {
        **fmu_keys("load"),
        "file": Key("path", "", doc="CSV with header time,F_ex (s, N)"),
    },
    "cosim": {
        "step": Key("float", 1e-4, lo=0, lo_open=True, unit="s", doc="communication step"),
        "coupling": Key("str", "gauss-seidel", choices=("jacobi", "gauss-seidel")),
    },
}

DEFAULTS_DOC = "Defaults are Table 6.1's standard EM unit with Section 6.3's activation settings."


def check_scenario(sc: dict[str, dict[str, Any]], where: str) -> dict[str, dict[str, Any]]:
    """Cross-key checks a per-key schema cannot express; raises :class:`InputError`."""
    run, coil, circ, det, load_ = sc["run"], sc["coil"], sc["circuit"], sc["detector"], sc["load"]
    rows = run["stop_time"] / run["output_interval"] + 1
    if rows > run["max_rows"]:
        raise InputError(
            where,
            "run.stop_time",
            run["stop_time"],
            f"a run of at most run.max_rows = {run['max_rows']} rows (this one makes "
            f"{rows:.3g} of output_interval = {run['output_interval']:g} s): a larger "
            f"output_interval, or raise run.max_rows",
        )
    steps = run["stop_time"] / sc["cosim"]["step"]
    if steps > run["max_steps"]:
        raise InputError(
            where,
            "run.stop_time",
            run["stop_time"],
            f"a run of at most run.max_steps = {run['max_steps']} steps (this one takes "
            f"{steps:.3g} of cosim.step = {sc['cosim']['step']:g} s): a larger cosim.step, "
            f"or raise run.max_steps",
        )
    if coil["eddy"] == "calibration" and not coil["calibration"]:
        raise InputError(
            where, "coil.calibration", "", "a calibration file when coil.eddy = 'calibration'", missing=True
        )
    law = check_coil_table(coil["table"], where) if coil["model"] == "table" else None
    if coil["cell_flux"] == "armature":
        check_armature(coil, law, where)
    if coil["eddy"] == "calibration":
        check_cells(coil["calibration"], where)
    if coil["eddy"] == "curve":
        check_eddy_curve(coil["eddy_curve"], where)
    if circ["suppression"] != "none" and circ["activation"] in ("capacitor", "inductor"):
        raise InputError(
            where,
            "circuit.suppression",
            circ["suppression"],
            "'none' with capacitor or inductor activation (not supported)",
        )
    if load_["mount_k"] > 0.0 and not load_["mount_m"] > 0.0:
        raise InputError(
            where, "load.mount_m", load_["mount_m"], "> 0 kg (the door side) when load.mount_k > 0"
        )
    if load_["kind"] == "table" and not load_["file"]:
        raise InputError(where, "load.file", "", "a CSV file when load.kind = 'table'", missing=True)
    if load_["kind"] == "table":
        check_table(load_["file"], where)
    if load_["kind"] == "ul1034" and load_["pullback"] >= load_["cable_length"]:
        raise InputError(
            where,
            "load.pullback",
            load_["pullback"],
            f"a number < cable_length = {load_['cable_length']} (m)",
        )
    if run["output_interval"] > run["stop_time"]:
        raise InputError(
            where,
            "run.stop_time",
            run["stop_time"],
            f"a number >= run.output_interval = {run['output_interval']} (s), "
            f"or a run.output_interval <= {run['stop_time']} (s)",
        )
    if det["method"] == "glr" and det["sigma"] == "learn" and det["noise_sigma"] == 0.0:
        raise InputError(
            where,
            "detector.sigma",
            "learn",
            "a number > 0 (V): sigma cannot be learned from noise-free samples (detector.noise_sigma = 0)",
        )
    if det["method"] == "glr" and det["sigma"] == "learn" and det["n_learn"] < 2:
        raise InputError(
            where,
            "detector.n_learn",
            det["n_learn"],
            "an integer >= 2 when the GLR learns sigma (detector.sigma = 'learn')",
        )
    return sc


def check_coil_table(path: str, where: str):
    """Read the ``coil.table`` of a ``coil.model = "table"`` scenario; returns the law."""
    from .lumped.coil_table import load_table_law

    if not path:
        raise InputError(where, "coil.table", "", "a FEM table CSV when coil.model = 'table'", missing=True)
    try:
        return load_table_law(path)
    except (OSError, ValueError) as exc:
        raise InputError(where, "coil.table", path, f"a table CSV of selfsense fem tables ({exc})") from None


def check_armature(coil: dict, law, where: str) -> None:
    """``coil.cell_flux = "armature"`` (set, or the calibration's ``[eddy] cell_flux``)
    needs a table law with the ``psi_a`` column and no eddy-displacement curve; raises
    :class:`InputError` otherwise."""
    if law is None:
        raise InputError(
            where,
            "coil.cell_flux",
            "armature",
            "'coil' with coil.model = 'analytic' (the armature's flux needs coil.model = 'table')",
        )
    if law.arm is None:
        raise InputError(
            where,
            "coil.table",
            coil["table"],
            "a table with the column psi_a (selfsense fem tables) when coil.cell_flux = 'armature'",
        )
    if coil["eddy"] == "curve":
        raise InputError(
            where, "coil.cell_flux", "armature", "'coil' with coil.eddy = 'curve' (the curve holds no cells)"
        )
    bad = law.negative_leakage()
    if bad is not None:
        from .lumped.coil_table import LEAKAGE_FLOOR

        raise InputError(
            where,
            "coil.table",
            coil["table"],
            f"a table whose leakage psi - psi_a is >= -{100 * LEAKAGE_FLOOR:g} % of psi at every grid "
            f"point when coil.cell_flux = 'armature' (here {100 * bad[2]:.3g} % at x = {bad[0]:g} m, "
            f"i = {bad[1]:g} A: psi_a above psi)",
        )


def cell_flux_default(coil: dict) -> str:
    """``coil.cell_flux`` of a scenario that does not set it: the calibration's ``[eddy]
    cell_flux`` with ``coil.eddy = "calibration"``, else ``"coil"``."""
    if coil["eddy"] != "calibration" or not coil["calibration"]:
        return "coil"
    from .calibration import load_cell_flux

    return load_cell_flux(coil["calibration"])


def check_eddy_curve(path: str, where: str):
    """Read the ``coil.eddy_curve`` of a ``coil.eddy = "curve"`` scenario; returns the
    :class:`~cosim.lumped.eddy_curve.EddyCurve`."""
    from .lumped.eddy_curve import load_eddy_curve

    if not path:
        raise InputError(
            where, "coil.eddy_curve", "", "a CSV 'time,x_eddy' when coil.eddy = 'curve'", missing=True
        )
    try:
        return load_eddy_curve(path)
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise InputError(
            where, "coil.eddy_curve", path, f"a CSV with columns time, x_eddy (s, m), time increasing ({exc})"
        ) from None


def check_cells(path: str, where: str) -> None:
    """Check that a calibration file has no more eddy cells than the coil FMU holds
    (``size`` of its ``R_e`` array), so both engines take the same files."""
    from .calibration import load_eddy

    n, most = load_eddy(path).R_e.size, max_eddy_cells()
    if n > most:
        raise InputError(
            where,
            "coil.calibration",
            path,
            f"a file of at most {most} eddy cells (the coil FMU's R_e array; it has {n})",
        )


def check_table(path: str, where: str) -> None:
    """Check a ``load.kind = "table"`` CSV: header ``time,F_ex``, then rows of two finite
    numbers with increasing time (a spreadsheet export's UTF-8 BOM and CRLF line endings
    are fine); raises :class:`InputError` naming the file and the row."""
    try:
        with open(path, encoding="utf-8-sig") as fh:
            lines = fh.read().splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(where, "load.file", path, f"a readable UTF-8 CSV ({exc})") from None
    header = lines[0].strip().replace(" ", "") if lines else ""
    if header != "time,F_ex":
        raise InputError(where, "load.file", path, f"a CSV whose header is 'time,F_ex' (found {header!r})")
    t_prev, rows = -math.inf, 0
    for row, line in enumerate(lines[1:], start=2):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        cells = [c.strip() for c in line.split(",")]
        try:
            t, F = (float(c) for c in cells) if len(cells) == 2 else (None, None)
        except ValueError:
            t = F = None
        if t is None or F is None:
            raise InputError(
                where, "load.file", path, f"two numbers 'time,F_ex' on row {row} (found {line!r})"
            )
        if not (math.isfinite(t) and math.isfinite(F)):
            raise InputError(where, "load.file", path, f"finite numbers on row {row} (found {line!r})")
        if not t > t_prev:
            raise InputError(
                where, "load.file", path, f"increasing time: row {row} has time {t:g} after {t_prev:g}"
            )
        t_prev, rows = t, rows + 1
    if rows < 2:
        raise InputError(where, "load.file", path, f"at least 2 data rows below the header (found {rows})")


def load_scenario(path: str | Path, overrides: Sequence[str] = ()) -> dict[str, dict[str, Any]]:
    """Read and check a scenario file (with ``--set`` overrides).

    Returns
    -------
    dict
        Every section of :data:`SCENARIO_SPEC` with every key, defaults filled in.
    """
    sc = load(path, SCENARIO_SPEC, overrides)
    given = "cell_flux" in load_file(path).get("coil", {}) or any(
        parse_override(o)[:2] == ("coil", "cell_flux") for o in overrides
    )
    if not given:  # the calibration's [eddy] cell_flux
        sc["coil"]["cell_flux"] = cell_flux_default(sc["coil"])
    return check_scenario(sc, str(path))
