"""A scenario as a system of FMU instances: parameters, connections, master-side rules.

:func:`lock_system` maps a checked scenario (``cosim.scenario.load_scenario``) onto the
four lock FMUs of ``fmus/`` (``coil``, ``circuit``, ``detector``, ``load``): one parameter
dict per instance with the FMU's own names and codes (``fmus/README.md``), the
connections of the series-Thevenin drive interface, and what the FMUs cannot do
themselves and the master does (:class:`MasterRules`: ``restore = "flux"``,
``t_trigger``). Both the co-simulation master (:mod:`cosim.master`) and the SSP export
(:mod:`cosim.ssp`) read this one description.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .errors import InputError

__all__ = ["INSTANCES", "CONNECTIONS", "CODES", "MasterRules", "LockSystem", "lock_system"]

#: Instance names, each the name of its FMU (``<name>.fmu``).
INSTANCES = ("load", "detector", "coil", "circuit")

#: (source instance, output) -> (target instance, input).
CONNECTIONS = (
    (("load", "F_ex"), ("coil", "F_ex")),
    (("circuit", "V_th"), ("coil", "V_th")),
    (("circuit", "R_th"), ("coil", "R_th")),
    (("circuit", "L_th"), ("coil", "L_th")),
    (("circuit", "S_th"), ("coil", "S_th")),
    (("circuit", "i_join"), ("coil", "i_join")),
    (("coil", "i"), ("circuit", "i")),
    (("coil", "q"), ("circuit", "q")),
    (("coil", "V_sens"), ("detector", "V_sens")),
    (("detector", "alarm"), ("circuit", "alarm")),
    (("detector", "t_alarm"), ("circuit", "t_alarm")),
)

#: Enumeration codes of the FMUs' Integer parameters (fmus/README.md).
CODES = {
    "activation": {"none": 0, "direct": 1, "capacitor": 2, "inductor": 3},
    "junction": {"flux": 0, "energy": 1},
    "method": {"none": 0, "glr": 1, "threshold": 2},
    "kind": {"step": 0, "pulse": 1, "table": 2, "ul1034": 3},
    "initial": {"standby": 0, "zero": 1},
}

FMU_MAX_WINDOW = 8192          # detector FMU: M and n_learn limits
FMU_MAX_SEED = 2**31 - 1       # detector FMU: seed is an FMI Integer
FMU_MAX_EDDY = 8               # coil FMU: R_e[1..8], G_e[1..8]
MU0 = 4e-7 * math.pi


@dataclass(frozen=True)
class MasterRules:
    """What the master does beyond passing values along the connections.

    Attributes
    ----------
    flux_restore_L0 : float or None
        ``restore = "flux"``: during activation the circuit's restoration test
        ``i >= i_safe`` is fed ``psi / L(0)`` instead of the coil current, so it fires
        when ``psi >= L(0) i_safe`` (H; ``None`` for the current rule).
    t_trigger : float or None
        Start activation at this time whatever the detector says (s): the master drives
        the circuit's ``alarm``/``t_alarm`` inputs instead of the detector.
    """

    flux_restore_L0: float | None = None
    t_trigger: float | None = None
    t_switch: float = 0.0


@dataclass
class LockSystem:
    """The lock as FMU instances.

    Attributes
    ----------
    params : dict
        Instance name -> {FMU variable name: value} (Python bool/int/float/str; the
        master picks the FMI type from the model description).
    connections : tuple
        See :data:`CONNECTIONS`.
    rules : MasterRules
    """

    params: dict[str, dict]
    connections: tuple = CONNECTIONS
    rules: MasterRules = field(default_factory=MasterRules)


def _eddy(coil: dict, where: str) -> dict:
    if coil["eddy"] != "calibration":
        return {"n_e": 0}
    from .calibration import load_eddy

    cells = load_eddy(coil["calibration"])
    n = int(cells.R_e.size)
    if n > FMU_MAX_EDDY:
        raise InputError(where, "coil.calibration", coil["calibration"],
                         f"at most {FMU_MAX_EDDY} eddy cells for the coil FMU (the file has {n})")
    out = {"n_e": n}
    for k in range(n):
        out[f"R_e[{k + 1}]"] = float(cells.R_e[k])
        out[f"G_e[{k + 1}]"] = float(cells.G_e[k])
    return out


def lock_system(sc: dict, where: str = "scenario") -> LockSystem:
    """Map a checked scenario onto the four lock FMUs.

    Parameters
    ----------
    sc : dict
        Checked scenario (every section and key present).
    where : str
        File name for error messages.

    Raises
    ------
    InputError
        For values the FMUs cannot represent (e.g. ``detector.M > 8192``).
    """
    coil, circ, det, load, run = sc["coil"], sc["circuit"], sc["detector"], sc["load"], sc["run"]
    p_coil = {"N": coil["N"], "A_eq": coil["A_eq"], "l": coil["l"], "x0": coil["x0"], "R_c": coil["R_c"],
              "m": coil["m"] + coil["m_door"], "junction": CODES["junction"][circ["junction"]],
              "initial": CODES["initial"][run["initial"]]}
    p_coil.update(_eddy(coil, where))
    p_circ = {k: circ[k] for k in ("V_sup", "Z_x", "V_up", "C", "V_C0", "L_s", "i_2", "i_safe", "t_switch",
                                   "R_on", "R_s")}
    p_circ["activation"] = CODES["activation"][circ["activation"]]
    for key in ("M", "n_learn"):
        if det[key] > FMU_MAX_WINDOW:
            raise InputError(where, f"detector.{key}", det[key],
                             f"an integer <= {FMU_MAX_WINDOW} for the detector FMU (selfsense run)")
    if run["seed"] > FMU_MAX_SEED:
        raise InputError(where, "run.seed", run["seed"], f"an integer <= {FMU_MAX_SEED} for the detector FMU")
    p_det = {"method": CODES["method"][det["method"]], "T_s": det["T_s"], "M": det["M"], "h": det["h"],
             "noise_sigma": det["noise_sigma"], "n_learn": det["n_learn"], "threshold": det["threshold"],
             "seed": run["seed"], "adc_lsb": det["adc_lsb"],
             "learn_theta0": det["theta0"] == "learn", "learn_sigma": det["sigma"] == "learn"}
    if det["theta0"] != "learn":
        p_det["theta0"] = float(det["theta0"])
    if det["sigma"] != "learn":
        p_det["sigma"] = float(det["sigma"])
    p_load = {k: load[k] for k in ("F", "t_start", "F_peak", "duration", "pullback", "ram_mass",
                                   "cable_length", "buffer_k", "buffer_n", "buffer_c", "transfer")}
    p_load["kind"] = CODES["kind"][load["kind"]]
    if load["kind"] == "table":
        p_load["file"] = str(load["file"])
    L0 = None
    if circ["restore"] == "flux":
        L0 = coil["N"] ** 2 * MU0 * coil["A_eq"] / (coil["l"] + coil["x0"])
    trig = None
    if circ["t_trigger"] != "none" and circ["activation"] != "none":
        trig = float(circ["t_trigger"])
        if trig < circ["t_switch"]:
            # the circuit FMU activates at t_alarm + t_switch with t_alarm >= 0
            raise InputError(where, "circuit.t_trigger", trig,
                             f"a time >= circuit.t_switch = {circ['t_switch']} s for selfsense run")
    params = {"load": p_load, "detector": p_det, "coil": p_coil, "circuit": p_circ}
    return LockSystem(params, CONNECTIONS, MasterRules(L0, trig, circ["t_switch"]))
