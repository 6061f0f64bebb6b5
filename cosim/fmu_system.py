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

from dataclasses import dataclass

from .errors import InputError

__all__ = ["INSTANCES", "CONNECTIONS", "LockSystem", "lock_system"]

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
    (("coil", "psi"), ("circuit", "psi")),
    (("coil", "V_sens"), ("detector", "V_sens")),
    (("detector", "alarm"), ("circuit", "alarm")),
    (("detector", "t_alarm"), ("circuit", "t_alarm")),
)

FMU_MAX_WINDOW = 8192          # detector FMU: M and n_learn limits
FMU_MAX_EDDY = 8               # coil FMU: R_e[1..8], G_e[1..8]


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
    """

    params: dict[str, dict]
    connections: tuple = CONNECTIONS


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
        For values the FMUs cannot represent (e.g. ``detector.M > 8192``, more than
        8 eddy cells).
    """
    from fmus.parameters import fmu_parameters

    from .calibration import load_eddy

    coil, det = sc["coil"], sc["detector"]
    R_e = G_e = ()
    if coil["eddy"] == "calibration":
        cells = load_eddy(coil["calibration"])
        if cells.R_e.size > FMU_MAX_EDDY:
            raise InputError(where, "coil.calibration", coil["calibration"],
                             f"at most {FMU_MAX_EDDY} eddy cells for the coil FMU (the file has {cells.R_e.size})")
        R_e, G_e = cells.R_e.tolist(), cells.G_e.tolist()
    for key in ("M", "n_learn"):
        if det[key] > FMU_MAX_WINDOW:
            raise InputError(where, f"detector.{key}", det[key],
                             f"an integer <= {FMU_MAX_WINDOW} for the detector FMU (selfsense run)")
    params = fmu_parameters(sc, R_e, G_e)
    if coil.get("model", "analytic") == "table":
        # the coil FMU reads the same CSV itself (no Python at run time)
        from pathlib import Path

        from .scenario import check_coil_table

        law = check_coil_table(coil["table"], where)
        params["coil"]["table_file"] = str(Path(coil["table"]).resolve())
        params["coil"]["table_x_ref"] = law.x_ref
    return LockSystem(params, CONNECTIONS)
