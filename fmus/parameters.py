"""Scenario sections (plain dicts) to FMU start values.

The scenario keys of DESIGN.md are the FMU parameter names; this module does the few
translations a master needs: word choices to the Integer codes of the specs, ``"learn"``
to the Booleans ``learn_theta0``/``learn_sigma``, ``"none"`` times to -1, the eddy cells
to ``n_e``/``R_e[k]``/``G_e[k]``, the door mass into the moving mass, ``junction`` (a
circuit key) to the coil, and ``L_0`` (restore by flux) from the coil. It takes plain
values, so :mod:`fmus` stays independent of :mod:`cosim`.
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


def fmu_parameters(sc: dict, R_e=(), G_e=()) -> dict:
    """Start values of the four FMUs for a checked scenario.

    Parameters
    ----------
    sc : dict
        Sections ``run``, ``coil``, ``circuit``, ``detector``, ``load`` with every key
        (as returned by the scenario loader), SI units.
    R_e, G_e : sequence of float
        Foster eddy cells (A/Wb, S), at most 8; empty for none.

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
    run, coil, circ, det, load = (dict(sc[k]) for k in ("run", "coil", "circuit", "detector", "load"))
    if len(R_e) != len(G_e) or len(R_e) > 8:
        raise FmuError(f"eddy cells: {len(R_e)} R_e and {len(G_e)} G_e; need equal lengths <= 8")
    if not 0 <= int(run["seed"]) <= 2**64 - 1:
        raise FmuError(f"run.seed = {run['seed']}: seeds are 0 .. 2^64 - 1")
    c = {k: float(coil[k]) for k in ("N", "A_eq", "l", "x0", "R_c")}
    c["m"] = float(coil["m"]) + float(coil.get("m_door", 0.0))
    c["n_e"] = len(R_e)
    for k, (r, g) in enumerate(zip(R_e, G_e)):
        c[f"R_e[{k + 1}]"], c[f"G_e[{k + 1}]"] = float(r), float(g)
    c["junction"] = _code("coil", "junction", circ.get("junction", "flux"))
    c["initial"] = _code("coil", "initial", run.get("initial", "standby"))
    ci = {k: circ[k] for k in ("V_sup", "Z_x", "V_up", "C", "V_C0", "L_s", "i_2", "i_safe", "t_switch",
                               "R_on", "R_s")
          if k in circ}
    ci["activation"] = _code("circuit", "activation", circ["activation"])
    ci["restore"] = _code("circuit", "restore", circ.get("restore", "current"))
    trig = circ.get("t_trigger", "none")
    ci["t_trigger"] = -1.0 if trig == "none" else float(trig)
    ci["L_0"] = c["N"] ** 2 * MU0 * c["A_eq"] / (c["l"] + c["x0"])
    d = {k: det[k] for k in ("T_s", "M", "h", "noise_sigma", "n_learn", "threshold", "adc_lsb") if k in det}
    d["method"] = _code("detector", "method", det["method"])
    d["seed"], d["seed_high"] = split_seed(int(run["seed"]))
    for key in ("theta0", "sigma"):
        learn = det.get(key, "learn") == "learn"
        d[f"learn_{key}"] = learn
        if not learn:
            d[key] = float(det[key])
    lo = {k: load[k] for k in ("F", "t_start", "F_peak", "duration", "pullback", "ram_mass", "cable_length",
                                "buffer_k", "buffer_n", "buffer_c", "transfer") if k in load}
    lo["kind"] = _code("load", "kind", load["kind"])
    if load.get("file"):
        lo["file"] = str(load["file"])
    return {"coil": c, "circuit": ci, "detector": d, "load": lo}
