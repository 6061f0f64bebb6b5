"""Scenario sections (plain dicts) to FMU start values.

Which scenario key feeds which FMU parameter is data: the ``scenario = "section.key"``
entry of the parameter in its ``model.toml``. :func:`fmu_parameters` copies those values
(word choices to the Integer codes of the specs) and does the few translations that are
not one key to one variable: ``"learn"`` to the Booleans ``learn_theta0``/``learn_sigma``,
``t_trigger = "none"`` to -1, the eddy cells to ``n_e``/``R_e[k]``/``G_e[k]``, ``coil.eddy = "curve"`` to
``eddy_curve_file`` (absolute path), the door
mass into the moving mass, the 64-bit seed into two Integers and ``L_0`` (restore by
flux) from the coil. It takes plain values, so :mod:`fmus` stays independent of
:mod:`cosim`.
"""

from __future__ import annotations

import math

from .errors import FmuError
from .spec import load_spec

__all__ = ["fmu_parameters", "split_seed", "MU0"]

MU0 = 4e-7 * math.pi  # H/m, as in the coil FMU


def split_seed(seed: int) -> tuple[int, int]:
    """The 64-bit seed as the detector FMU's two signed 32-bit Integers (seed, seed_high).

    Parameters
    ----------
    seed : int
        Non-negative 64-bit seed.

    Examples
    --------
    >>> split_seed(9223372036854775813)
    (5, -2147483648)
    """

    def signed(u):
        return u - 2**32 if u >= 2**31 else u

    return signed(seed & 0xFFFFFFFF), signed((seed >> 32) & 0xFFFFFFFF)


def _code(model: str, key: str, word: str) -> int:
    codes = load_spec(model).by_name(key).codes or {}
    if word not in codes:
        raise FmuError(f"{model}.{key} = {word!r}: allowed {', '.join(codes)}")
    return codes[word]


def _mapped(model: str, sc: dict) -> dict:
    """The parameters of ``model`` that name a scenario key present in ``sc``, as FMU values
    (a word of a Real key, e.g. ``"learn"``, is left to the translations)."""
    out: dict[str, bool | int | float | str] = {}
    for v in load_spec(model).variables:
        if not v.scenario:
            continue
        sec, key = v.scenario.split(".")
        if key not in sc.get(sec, {}):
            continue
        value = sc[sec][key]
        if v.codes is not None:
            out[v.name] = _code(model, v.name, value)
        elif v.type == "Real" and not isinstance(value, str):
            out[v.name] = float(value)
        elif v.type == "Integer":
            out[v.name] = int(value)
    return out


def _coil_table(coil: dict) -> tuple[str, float]:
    """``table_file`` (absolute path, "" for the analytic law) and ``table_x_ref`` (the
    table's residual gap ``x0_m`` from its ``.json``, else 12.6 um) of ``coil.model``."""
    import json
    from pathlib import Path

    if coil.get("model", "analytic") != "table":
        return "", 1.26e-5
    path = Path(coil["table"]).resolve()
    js = path.with_suffix(".json")
    x_ref = json.loads(js.read_text()).get("x0_m", 1.26e-5) if js.is_file() else 1.26e-5
    return str(path), float(x_ref)


def fmu_parameters(sc: dict, R_e=(), G_e=()) -> dict:
    """Start values of the four FMUs for a checked scenario.

    Parameters
    ----------
    sc : dict
        Sections ``run``, ``coil``, ``circuit``, ``detector``, ``load`` with every key
        (as returned by the scenario loader), SI units.
    R_e, G_e : sequence of float
        Foster eddy cells (A/Wb, S), at most the size of the coil FMU's ``R_e`` array (8);
        empty for none.

    Returns
    -------
    dict
        ``{"coil": {...}, "circuit": {...}, "detector": {...}, "load": {...}}``.

    Examples
    --------
    >>> sc = {"run": {"seed": 1, "initial": "standby"},
    ...       "coil": {"N": 870.0, "A_eq": 0.0016, "l": 6.11e-5, "x0": 0.0, "R_c": 54.5, "m": 1.58},
    ...       "circuit": {"activation": "direct", "junction": "flux", "restore": "current",
    ...                   "t_trigger": "none"},
    ...       "detector": {"method": "glr", "theta0": "learn", "sigma": 0.01},
    ...       "load": {"kind": "step", "file": ""}}
    >>> p = fmu_parameters(sc)
    >>> p["circuit"]["activation"], p["detector"]["learn_theta0"], p["detector"]["learn_sigma"]
    (1, True, False)
    """
    run, coil, circ, det = (dict(sc.get(k, {})) for k in ("run", "coil", "circuit", "detector"))
    n_cells = load_spec("coil").size("R_e")
    if len(R_e) != len(G_e) or len(R_e) > n_cells:
        raise FmuError(f"eddy cells: {len(R_e)} R_e and {len(G_e)} G_e; need equal lengths <= {n_cells}")
    if not 0 <= int(run.get("seed", 0)) <= 2**64 - 1:
        raise FmuError(f"run.seed = {run['seed']}: seeds are 0 .. 2^64 - 1")
    out = {model: _mapped(model, sc) for model in ("coil", "circuit", "detector", "load")}
    c, ci, d, lo = (out[k] for k in ("coil", "circuit", "detector", "load"))
    c["m"] = float(coil["m"]) + float(coil.get("m_door", 0.0))
    c["n_e"] = len(R_e)
    for k, (r, g) in enumerate(zip(R_e, G_e)):
        c[f"R_e[{k + 1}]"], c[f"G_e[{k + 1}]"] = float(r), float(g)
    if coil.get("model", "analytic") == "table":  # a String only when used (FMPy's SSP sets no Strings)
        c["table_file"], c["table_x_ref"] = _coil_table(coil)
    if coil.get("eddy", "none") == "curve":  # the eddy-displacement curve x_eddy(t), read by the FMU
        from pathlib import Path

        c["eddy_curve_file"] = str(Path(coil["eddy_curve"]).resolve())
    trig = circ.get("t_trigger", "none")
    ci["t_trigger"] = -1.0 if trig == "none" else float(trig)
    ci["L_0"] = c["N"] ** 2 * MU0 * c["A_eq"] / (c["l"] + c["x0"])
    d["seed"], d["seed_high"] = split_seed(int(run.get("seed", 0)))
    for key in ("theta0", "sigma"):
        d[f"learn_{key}"] = det.get(key, "learn") == "learn"
    if sc.get("load", {}).get("file"):
        lo["file"] = str(sc["load"]["file"])
    return out
