"""The scenario file format (DESIGN.md), loaded with a strict schema check.

One scenario drives both engines (``selfsense run`` with FMUs, ``selfsense reference``
monolithic). ``SCENARIO_SPEC`` is the contract: section -> key -> :class:`~cosim.schema.Key`.
Add keys freely; rename none.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Sequence

from .lumped import loads
from .errors import InputError
from .schema import REQUIRED, Key, load

__all__ = ["SCENARIO_SPEC", "load_scenario", "check_scenario", "check_table", "DEFAULTS_DOC"]

INF = math.inf

SCENARIO_SPEC: dict[str, dict[str, Key]] = {
    "meta": {
        "title": Key("str", "", doc="one-line title of the scenario"),
        "description": Key("str", "", doc="free text"),
    },
    "run": {
        "stop_time": Key("float", 0.2, lo=0, lo_open=True, unit="s", doc="end of the run"),
        "output_interval": Key("float", 1e-4, lo=0, lo_open=True, unit="s",
                               doc="spacing of the rows of results.csv"),
        "seed": Key("int", 0, lo=0, hi=2**63 - 1, doc="seed of the detector noise"),
        "initial": Key("str", "standby", choices=("standby", "zero"),
                       doc="start from the steady stand-by state, or switch on from zero current"),
        "x_fail": Key("float", 5e-3, lo=0, lo_open=True, unit="m",
                      doc="armature opening counted as a break-in (held = false)"),
    },
    "coil": {
        "N": Key("float", 870.0, lo=0, lo_open=True, doc="number of turns"),
        "A_eq": Key("float", 0.0016, lo=0, lo_open=True, unit="m^2",
                    doc="equivalent cross-section (5.7)"),
        "l": Key("float", 6.11e-5, lo=0, unit="m", doc="equivalent core length (5.8)"),
        "x0": Key("float", 0.0, lo=0, unit="m", doc="residual gap (surface roughness)"),
        "R_c": Key("float", 54.5, lo=0, lo_open=True, unit="ohm", doc="coil resistance"),
        "m": Key("float", 1.58, lo=0, lo_open=True, unit="kg", doc="armature mass"),
        "m_door": Key("float", 0.0, lo=0, unit="kg",
                      doc="effective mass of the door moving with the armature (moving mass m + m_door)"),
        "eddy": Key("str", "none", choices=("none", "calibration"),
                    doc="lumped eddy cells from a calibration file"),
        "calibration": Key("path", "", doc="calibration TOML with [eddy] R_e, G_e lists"),
        "model": Key("str", "analytic", choices=("analytic", "table"),
                     doc="static magnetic law: analytic reluctance (l + x0 + x)/(mu0 A_eq), or "
                         "the FEM table psi(x, i) of coil.table (leakage, fringing, saturation)"),
        "table": Key("path", "", doc="FEM static table CSV (selfsense fem tables) when "
                                     "coil.model = 'table'"),
    },
    "circuit": {
        "V_sup": Key("float", 12.2, lo=0, lo_open=True, unit="V", doc="nominal supply"),
        "Z_x": Key("float", 500.0, lo=0, unit="ohm", doc="stand-by series resistance"),
        "activation": Key("str", "direct", choices=("none", "direct", "capacitor", "inductor")),
        "V_up": Key("float", 95.0, lo=0, lo_open=True, unit="V",
                    doc="high-voltage supply (direct and capacitor activation)"),
        "C": Key("float", 500e-6, lo=0, lo_open=True, unit="F", doc="activation capacitor"),
        "V_C0": Key("float", 0.0, unit="V", doc="capacitor voltage at activation (aiding > 0)"),
        "L_s": Key("float", 0.1, lo=0, lo_open=True, unit="H", doc="supplementary inductor"),
        "i_2": Key("float", 0.5, lo=0, unit="A", doc="stand-by current of the supplementary inductor"),
        "R_s": Key("float", 0.0, lo=0, unit="ohm", doc="resistance of the supplementary inductor"),
        "junction": Key("str", "flux", choices=("flux", "energy"),
                        doc="rule of the inductor join: flux linkage (physical) or energy (5.68)"),
        "R_on": Key("float", 0.0, lo=0, unit="ohm", doc="on-resistance of the switches"),
        "i_safe": Key("float", 0.18, lo=0, lo_open=True, unit="A",
                      doc="current at which activation ends (restoration)"),
        "t_switch": Key("float", 0.0, lo=0, unit="s", doc="switching delay after the alarm"),
        "restore": Key("str", "current", choices=("current", "flux"),
                       doc="end activation when i >= i_safe (thesis) or when the flux linkage "
                           ">= L(0) i_safe (the flux the controller integrates from V_sens - R_c i)"),
        "t_trigger": Key("float", "none", lo=0, words=("none",), unit="s",
                         doc="start activation at this time whatever the detector says"),
    },
    "detector": {
        "method": Key("str", "none", choices=("glr", "threshold", "none"),
                      doc="no detector unless the scenario asks for one"),
        "T_s": Key("float", 1e-3, lo=0, lo_open=True, unit="s", doc="sampling period"),
        "M": Key("int", 20, lo=1, hi=100000, doc="GLR window size, samples"),
        "h": Key("float", 50.0, lo=0, lo_open=True, doc="GLR threshold"),
        "noise_sigma": Key("float", 0.0, lo=0, unit="V", doc="std of the added sensing noise"),
        "theta0": Key("float", "learn", words=("learn",), unit="V", doc="stand-by mean of V_sens"),
        "sigma": Key("float", "learn", lo=0, lo_open=True, words=("learn",), unit="V",
                     doc="std of V_sens assumed by the GLR"),
        "n_learn": Key("int", 50, lo=2, hi=10**7, doc="samples of the learning window"),
        "threshold": Key("float", 0.12, lo=0, lo_open=True, unit="V",
                         doc="threshold check: alarm this far below theta0"),
        "adc_lsb": Key("float", 0.0, lo=0, unit="V", doc="ADC quantisation step (0: none)"),
    },
    "load": {
        "kind": Key("str", "step", choices=("step", "pulse", "ul1034", "table")),
        "F": Key("float", 0.0, unit="N", doc="step force"),
        "t_start": Key("float", 0.01, lo=0, unit="s", doc="start of the load"),
        "F_peak": Key("float", 0.0, unit="N", doc="peak of the pulse"),
        "duration": Key("float", 0.05, lo=0, lo_open=True, unit="s", doc="pulse duration"),
        "pullback": Key("float", loads.UL_PULLBACK, lo=0, lo_open=True, unit="m",
                        doc="UL 1034 ram pull-back (35 in = 0.889 m)"),
        "ram_mass": Key("float", loads.UL_RAM_MASS, lo=0, lo_open=True, unit="kg"),
        "cable_length": Key("float", loads.UL_CABLE, lo=0, lo_open=True, unit="m"),
        "buffer_k": Key("float", round(loads.UL_BUFFER_K, 1), lo=0, lo_open=True,
                        unit="N/m^n", doc="buffer stiffness"),
        "buffer_n": Key("float", loads.UL_BUFFER_N, lo=1, hi=3, doc="buffer contact exponent"),
        "buffer_c": Key("float", 0.0, lo=0, unit="s/m", doc="buffer (Hunt-Crossley) damping"),
        "transfer": Key("float", round(loads.UL_TRANSFER, 6), lo=0, hi=1, lo_open=True,
                        doc="share of the buffer force carried by the lock"),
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
    if coil["l"] + coil["x0"] <= 0:
        raise InputError(where, "coil.x0", coil["x0"], "l + x0 > 0 (a finite reluctance at x = 0)")
    if coil["eddy"] == "calibration" and not coil["calibration"]:
        raise InputError(where, "coil.calibration", "", "a calibration file when coil.eddy = 'calibration'",
                         missing=True)
    if coil["model"] == "table":
        check_coil_table(coil["table"], where)
    if load_["kind"] == "table" and not load_["file"]:
        raise InputError(where, "load.file", "", "a CSV file when load.kind = 'table'", missing=True)
    if load_["kind"] == "table":
        check_table(load_["file"], where)
    if load_["kind"] == "ul1034" and load_["pullback"] >= load_["cable_length"]:
        raise InputError(where, "load.pullback", load_["pullback"],
                         f"a number < cable_length = {load_['cable_length']} (m)")
    if run["output_interval"] > run["stop_time"]:
        raise InputError(where, "run.output_interval", run["output_interval"],
                         f"a number <= stop_time = {run['stop_time']} (s)")
    if det["method"] == "glr" and det["sigma"] == "learn" and det["noise_sigma"] == 0.0:
        raise InputError(where, "detector.sigma", "learn",
                         "a number > 0 (V): sigma cannot be learned from noise-free samples "
                         "(detector.noise_sigma = 0)")
    return sc


def check_coil_table(path: str, where: str):
    """Read the ``coil.table`` of a ``coil.model = "table"`` scenario; returns the law."""
    from .lumped.coil_table import load_table_law

    if not path:
        raise InputError(where, "coil.table", "", "a FEM table CSV when coil.model = 'table'",
                         missing=True)
    try:
        return load_table_law(path)
    except (OSError, ValueError) as exc:
        raise InputError(where, "coil.table", path,
                         f"a table CSV of selfsense fem tables ({exc})") from None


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
            raise InputError(where, "load.file", path, f"two numbers 'time,F_ex' on row {row} (found {line!r})")
        if not (math.isfinite(t) and math.isfinite(F)):
            raise InputError(where, "load.file", path, f"finite numbers on row {row} (found {line!r})")
        if not t > t_prev:
            raise InputError(where, "load.file", path,
                             f"increasing time: row {row} has time {t:g} after {t_prev:g}")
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
    return check_scenario(sc, str(path))
