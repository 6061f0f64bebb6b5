"""A scenario as a system of FMU instances: parameters and connections.

:func:`lock_system` maps a checked scenario (``cosim.scenario.load_scenario``) onto the
four lock FMUs of ``fmus/`` (``coil``, ``circuit``, ``detector``, ``load``): one parameter
dict per instance with the FMU's own names and codes (:func:`fmus.parameters.fmu_parameters`,
``fmus/README.md``) and the connections of the series-Thevenin drive interface. The
FMUs carry every rule themselves (the circuit's ``restore = "flux"`` reads the coil's
``psi``; ``t_trigger`` is a circuit parameter), so the co-simulation master
(:mod:`cosim.master`) and the SSP export (:mod:`cosim.ssp`) read this one description.
"""

from __future__ import annotations

import math

import numpy as np

from .lumped.constants import MU0
from .lumped.ramp import ramp_metrics
from .system import Connection, Outputs, Retake, System

__all__ = ["INSTANCES", "CONNECTIONS", "RECORD", "lock_system", "lock_summary", "lock_events"]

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
    (("circuit", "V_s"), ("coil", "V_s")),
    (("coil", "i"), ("circuit", "i")),
    (("coil", "q_s"), ("circuit", "q")),
    (("coil", "psi"), ("circuit", "psi")),
    (("coil", "V_sens"), ("detector", "V_sens")),
    (("detector", "alarm"), ("circuit", "alarm")),
    (("detector", "t_alarm"), ("circuit", "t_alarm")),
    (("coil", "x"), ("load", "x_a")),
    (("coil", "v"), ("load", "v_a")),
)

#: Recorded variables, as results.csv columns ``instance.variable``.
RECORD = {
    "coil": (
        "i",
        "V_sens",
        "psi",
        "phi",
        "x",
        "v",
        "f_m",
        "x_eddy",
        "W_mag",
        "q",
        "P_eddy",
        "E_eddy",
        "E_join",
        "contact",
        "i_s",
        "q_s",
        "E_suppression",
        "E_ohm",
        "W_mech",
        "clamp",
    ),
    "circuit": ("mode", "V_th", "R_th", "P_supply", "E_supply", "v_C", "t_act", "t_restore", "restore_cause"),
    "detector": ("alarm", "g", "t_alarm", "y"),
    "load": ("F_ex",),
}


def lock_system(sc: dict, where: str = "scenario") -> System:
    """Map a checked scenario onto the four lock FMUs.

    Parameters
    ----------
    sc : dict
        Checked scenario (every section and key present).
    where : str
        File name of the scenario (unused: every value an FMU cannot take is refused when
        the scenario is loaded).

    Returns
    -------
    System
        The four instances with their start values, the connections of
        :data:`CONNECTIONS`, the recorded variables :data:`RECORD`, and the coupling rules
        (see the module docstring of :mod:`cosim.master`).

    Notes
    -----
    The scenario schema already holds every value within the FMUs' ranges (the
    FMU-backed keys are derived from the FMU specs, :mod:`cosim.fmu_keys`), the
    calibration file within the coil FMU's eddy cells (:func:`cosim.scenario.check_cells`).
    """
    from fmus.parameters import fmu_parameters

    from .calibration import load_eddy

    coil = sc["coil"]
    if coil.get("cell_flux", "coil") != "coil":
        from .errors import InputError
        from .fmu_keys import fmu_variables

        if "coil.cell_flux" not in fmu_variables():  # a coil FMU without the parameter
            raise InputError(
                where,
                "coil.cell_flux",
                coil["cell_flux"],
                "'coil' with the FMUs of this build (their coil has no cell_flux; "
                "selfsense reference runs 'armature')",
            )
    R_e = G_e = ()
    if coil["eddy"] == "calibration":
        cells = load_eddy(coil["calibration"])
        R_e, G_e = cells.R_e.tolist(), cells.G_e.tolist()
    params = fmu_parameters(sc, R_e, G_e)
    if coil.get("model", "analytic") == "table":
        # the coil FMU reads the same CSV itself (no Python at run time)
        from .scenario import check_coil_table

        law = check_coil_table(coil["table"], where)  # table_file, table_x_ref: fmu_parameters
        # restore = "flux": the circuit compares psi with psi(0, i_safe) of the same law
        i_safe = sc["circuit"]["i_safe"]
        params["circuit"]["L_0"] = law.psi(0.0, i_safe) / i_safe
    return System(
        instances=INSTANCES,
        params=params,
        connections=tuple(
            Connection(
                src, dst, derivatives=2 if src == ("load", "F_ex") else 0, at_point=src == ("coil", "q_s")
            )
            for src, dst in CONNECTIONS
        ),
        record=RECORD,
        propagation=("load", "circuit", "coil", "detector"),
        gauss_seidel=("detector", "coil", "circuit", "load"),
        retake=_activation_retake(sc),
        track_max=(("coil", "x"),),
    )


def _activation_retake(sc: dict) -> Retake | None:
    """Gauss-Seidel: the detector steps first, so an alarm sampled at ``t`` is seen once
    the circuit has taken ``[t - H, t]`` in stand-by; when the activation is due at ``t``
    the circuit's step is retaken with the alarm, so that it switches at ``t``."""
    if sc["circuit"]["activation"] == "none":
        return None
    t_switch = sc["circuit"]["t_switch"] + sc["circuit"].get("t_relay", 0.0)

    def armed(o: Outputs) -> bool:
        return o["circuit"]["mode"] == 0

    def due(o: Outputs, t: float, H: float) -> bool:
        d = o["detector"]
        return o["circuit"]["mode"] == 0 and bool(d["alarm"]) and d["t_alarm"] + t_switch <= t + 1e-9 * H

    return Retake("circuit", "detector", {"circuit": ("mode",), "detector": ("alarm", "t_alarm")}, armed, due)


def _when(v):
    return None if v is None or v < 0 or not math.isfinite(v) else float(v)


def lock_summary(sc: dict, c: dict, x_max: float, interrupted: bool, t_end: float, time=None) -> dict:
    """The figures of a lock co-simulation (``summary.json``, the same keys as the
    reference's), from the recorded columns ``c`` on the row times ``time`` (s) and the
    maximum opening ``x_max`` (m); without ``time`` no ramp metrics
    (:func:`cosim.lumped.ramp.ramp_metrics`)."""
    circ, coil, run = sc["circuit"], sc["coil"], sc["run"]
    i_sb = circ["V_sup"] / (coil["R_c"] + circ["Z_x"])
    mu_A = MU0 * coil["A_eq"]
    phi_sb = coil["N"] * i_sb * mu_A / (coil["l"] + coil["x0"])
    alarm = bool(c["detector.alarm"][-1])
    t_act = _when(c["circuit.t_act"][-1])
    return {
        "t_detect": _when(c["detector.t_alarm"][-1]) if alarm else None,
        "t_activate": _when(c["circuit.t_act"][-1]),
        "t_safe": _when(c["circuit.t_restore"][-1]),
        "restore_cause": {1: "margin", 2: "t_act_max"}.get(int(c["circuit.restore_cause"][-1])),
        "x_max": float(x_max),
        "x_final": float(c["coil.x"][-1]),
        "held": bool(c["coil.contact"][-1] > 0.5 and x_max < run["x_fail"]),
        "i_sb": i_sb,
        "V_sb": coil["R_c"] * i_sb,
        "P_standby": circ["V_sup"] * i_sb,
        "i_max": float(np.nanmax(c["coil.i"])),
        "f_m_standby": phi_sb**2 / (2 * mu_A),
        "E_supply": float(c["circuit.E_supply"][-1]),
        "E_eddy": float(c["coil.E_eddy"][-1]),
        "E_spark": float(c["coil.E_join"][-1]),
        "W_mag_change": float(c["coil.W_mag"][-1] - c["coil.W_mag"][0]),
        "E_ohm": float(c["coil.E_ohm"][-1]),
        "W_mech": float(c["coil.W_mech"][-1]),
        "E_suppression": float(c["coil.E_suppression"][-1]),
        "energy_residual": _energy_residual(circ, c),
        "seed": run["seed"],
        "interrupted": interrupted,
        "t_end": t_end,
    } | (
        {}
        if time is None
        else ramp_metrics(time, c["coil.i"], c["coil.f_m"], c["load.F_ex"], t_act, circ.get("i_n", 0.22))
    )


def _energy_residual(circ: dict, c: dict) -> float | None:
    """The co-simulation's energy books, J: supply less ohmic loss, eddy loss, change of
    magnetic energy, work on the armature, junction loss and the suppression element's
    energy (the reference's ``energy_residual``). ``None`` where the books hold terms the
    FMUs do not report: the capacitor's and the supplementary inductor's stored energy,
    the losses of a converter with a power limit or an efficiency below 1."""
    if circ["activation"] not in ("none", "direct"):
        return None
    if circ["activation"] == "direct" and (circ.get("P_in_max", 0.0) > 0.0 or circ.get("eta_up", 1.0) != 1.0):
        return None
    books = ("coil.E_ohm", "coil.E_eddy", "coil.W_mech", "coil.E_join", "coil.E_suppression")
    spent = sum(float(c[k][-1]) for k in books) + float(c["coil.W_mag"][-1] - c["coil.W_mag"][0])
    return float(c["circuit.E_supply"][-1]) - spent


def lock_events(c: dict) -> list:
    """Mode changes and the alarm of a lock co-simulation, as (time, text)."""
    ev = []
    ta = c["detector.t_alarm"][-1]
    if c["detector.alarm"][-1] > 0.5 and ta >= 0:
        ev.append((float(ta), "alarm"))
    for key, what in (("circuit.t_act", "activation"), ("circuit.t_restore", "restoration")):
        v = c[key][-1]
        if v >= 0:
            ev.append((float(v), what))
    return sorted(ev)
