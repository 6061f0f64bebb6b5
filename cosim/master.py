"""The co-simulation master: the four lock FMUs on FMPy's FMI 2.0 API, fixed step.

Life cycle: instantiate every FMU, ``setupExperiment``, enter initialisation, set the
scenario's parameters (:func:`cosim.fmu_system.lock_system`), propagate the initial
outputs along the connections (so the coil starts in the stand-by state of the
circuit's drive), exit initialisation, then take ``n = stop_time / H`` communication
steps of size ``H`` (``t_n = n H``), recording at every ``output_interval``, and
terminate.

Coupling (``cosim.coupling``):

- ``"jacobi"``: every FMU steps ``[t, t + H]`` on the inputs it holds at ``t``; then all
  outputs at ``t + H`` are propagated.
- ``"gauss-seidel"``: the FMUs step in the order detector, coil, circuit; the circuit
  takes the coil's current and the detector's alarm at ``t + H`` (its decisions are
  made at the end of its step), so restoration and activation lose one step less than
  in Jacobi. The charge ``q`` that closes the circuit's energy books at a mode change is
  always the value at the communication point. The load has no inputs: in both modes
  the coil follows ``F_ex(t) + F' tau + F'' tau^2/2`` from the load's output
  derivatives at ``t``.

Propagation at a communication point follows the direct feedthrough: the coil's state
outputs (``i``, ``q``) and the detector's alarm go to the circuit, the circuit's drive
and the load's force to the coil, then the coil's ``V_sens`` (which depends directly on
the drive) to the detector.

The FMUs carry every rule themselves: ``restore = "flux"`` (the circuit reads the coil's
``psi``) and ``t_trigger`` (a circuit parameter). Mode changes take effect at
communication points: the error in their times is O(H) (docs/cosim.md).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Callable

import numpy as np

from fmpy.fmi1 import FMICallException

from .errors import InputError, UserError
from .fmu_instance import Instance, check_fmu
from .fmu_system import CONNECTIONS, INSTANCES, LockSystem, lock_system
from .lumped.reference import RunResult

__all__ = ["RECORD", "cosimulate", "grid", "fmu_paths"]

#: Recorded variables, as results.csv columns ``instance.variable``.
RECORD = {
    "coil": ("i", "V_sens", "psi", "phi", "x", "v", "f_m", "x_eddy", "W_mag", "q", "P_eddy", "E_eddy",
             "E_join", "contact"),
    "circuit": ("mode", "V_th", "R_th", "P_supply", "E_supply", "v_C", "t_act", "t_restore"),
    "detector": ("alarm", "g", "t_alarm", "y"),
    "load": ("F_ex",),
}
_DRIVE = ("V_th", "R_th", "L_th", "S_th", "i_join")


def fmu_paths(folder: str | Path) -> dict[str, Path]:
    """``{instance: folder/<instance>.fmu}``, each checked (one-line error if missing)."""
    folder = Path(folder)
    out = {}
    for n in INSTANCES:
        p = folder / f"{n}.fmu"
        inputs = tuple(var for _src, (dst, var) in CONNECTIONS if dst == n)
        check_fmu(p, RECORD[n] + inputs)
        out[n] = p
    return out


def grid(sc: dict, where: str = "scenario") -> tuple[float, int, int]:
    """Communication step ``H`` (s), number of steps, and steps per output row.

    Raises :class:`InputError` unless ``H`` divides ``run.stop_time`` and
    ``run.output_interval`` (to 1e-9 relative)."""
    H, T, dt = sc["cosim"]["step"], sc["run"]["stop_time"], sc["run"]["output_interval"]
    n = round(T / H)
    if n < 1 or abs(n * H - T) > 1e-9 * T:
        raise InputError(where, "cosim.step", H, f"a step that divides run.stop_time = {T} s")
    every = round(dt / H)
    if every < 1 or abs(every * H - dt) > 1e-9 * dt:
        raise InputError(where, "cosim.step", H, f"a step that divides run.output_interval = {dt} s")
    return H, n, every


def cosimulate(sc: dict, fmus: str | Path | dict, where: str = "scenario",
               progress: Callable[[float], None] | None = None, compat: str | None = None) -> RunResult:
    """Run a checked scenario on the FMUs.

    Parameters
    ----------
    sc : dict
        Checked scenario.
    fmus : path-like or dict
        Folder holding ``coil.fmu``, ``circuit.fmu``, ``detector.fmu``, ``load.fmu``, or
        ``{instance: path}``.
    where : str
        Scenario file name for messages.
    progress : callable, optional
        Called with the fraction done (0..1) now and then.
    compat : {None, "fmpy-ssp"}
        ``"fmpy-ssp"``: reproduce the conventions of ``fmpy.ssp.simulate_ssp`` (Jacobi,
        every connected input 0 during the first step, no input derivatives), to test
        the exported SSP file against FMPy's own SSP master (docs/cosim.md).

    Returns
    -------
    RunResult
        ``columns`` named ``instance.variable``; ``summary`` with the same figures as the
        reference (``t_detect``, ``t_activate``, ``t_safe``, ``x_max``, ``held``, ...) and
        ``interrupted`` (True if Ctrl-C stopped the run; the result then holds the rows
        done so far).
    """
    system = lock_system(sc, where)
    H, n_steps, every = grid(sc, where)
    paths = fmus if isinstance(fmus, dict) else fmu_paths(fmus)
    inst: dict[str, Instance] = {}
    try:
        for name in INSTANCES:
            inst[name] = Instance(paths[name], name)
        return _run(sc, system, inst, H, n_steps, every, progress, compat, where)
    finally:
        for x in inst.values():
            x.close()


def _run(sc, system: LockSystem, inst, H, n_steps, every, progress, compat, where) -> RunResult:
    coil, circ, det, load = inst["coil"], inst["circuit"], inst["detector"], inst["load"]
    if compat not in (None, "fmpy-ssp"):
        raise ValueError(f"compat = {compat!r}: expected None or 'fmpy-ssp'")
    gs = sc["cosim"]["coupling"] == "gauss-seidel" and compat is None
    T = sc["run"]["stop_time"]
    for x in inst.values():
        x.fmu.setupExperiment(startTime=0.0, stopTime=T)
    for name, x in inst.items():
        for var, value in system.params[name].items():
            try:
                x.set({var: value})
            except FMICallException:
                raise UserError(f"{where}: the {name} FMU refuses {var} = {value!r}: {x.last_message()} "
                                f"(see fmus/models/{name}/README.md)") from None
    for x in inst.values():
        x.fmu.enterInitializationMode()

    get_coil_state = coil.getter(("i", "q", "psi"))
    t_switch = sc["circuit"]["t_switch"]
    get_alarm = det.getter(("alarm", "t_alarm"))
    get_drive = circ.getter(_DRIVE + ("mode",))
    get_force = load.getter(("F_ex",))
    get_vsens = coil.getter(("V_sens",))
    getters = {k: inst[k].getter(v) for k, v in RECORD.items()}
    vr_F = coil.vr(["F_ex"])
    vr_Fout = load.vr(["F_ex"])
    vr_circ_in = circ.vr(["i", "q", "psi", "alarm", "t_alarm"])
    vr_drive_in = coil.vr(list(_DRIVE) + ["F_ex"])
    vr_vsens_in = det.vr(["V_sens"])
    stepping = [False]

    def alarm_inputs():
        return tuple(get_alarm())

    def set_circuit(i, q, psi, alarm, t_alarm):
        circ.fmu.setReal(vr_circ_in[:3] + vr_circ_in[4:], [i, q, psi, t_alarm])
        circ.fmu.setBoolean(vr_circ_in[3:4], [bool(alarm)])

    def propagate():
        """Outputs at the present communication point -> inputs, in feedthrough order."""
        set_circuit(*get_coil_state(), *alarm_inputs())
        drive = get_drive()[:5]
        F = get_force()[0]
        coil.fmu.setReal(vr_drive_in, drive + [F])
        if stepping[0] and compat is None:   # input derivatives of F_ex over the next step (orders 1 and 2)
            d1 = load.fmu.getRealOutputDerivatives(vr_Fout, [1])
            d2 = load.fmu.getRealOutputDerivatives(vr_Fout, [2])
            coil.fmu.setRealInputDerivatives(vr_F, [1], d1)
            coil.fmu.setRealInputDerivatives(vr_F, [2], d2)
        det.fmu.setReal(vr_vsens_in, get_vsens())

    propagate()
    for x in inst.values():
        x.fmu.exitInitializationMode()
        x.started = True
    stepping[0] = True
    propagate()
    if compat == "fmpy-ssp":      # simulate_ssp starts every connector at 0
        for (_src, (dst, var)) in system.connections:
            inst[dst].set({var: False if inst[dst].vars[var].type == "Boolean" else 0.0})

    n_rows = n_steps // every + 1
    names = [f"{k}.{v}" for k, vs in RECORD.items() for v in vs]
    data = np.full((n_rows, len(names)), np.nan)
    time = np.arange(n_rows) * (every * H)

    def record(row):
        vals = []
        for k in RECORD:
            vals.extend(getters[k]())
        data[row] = vals

    record(0)
    ix = names.index("coil.x")
    x_max = float(data[0, ix])
    get_x = coil.getter(("x",))
    interrupted = False
    can_activate = sc["circuit"]["activation"] != "none"
    saved = None          # circuit state before its last step (Gauss-Seidel activation)
    done = 0
    last_report = 0
    try:
        for n in range(n_steps):
            t = n * H
            mode = get_drive()[5]
            _i, q, _psi = get_coil_state()
            if gs:
                det.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
                alarm = alarm_inputs()
                if (mode == 0 and can_activate and alarm[0] and saved is not None
                        and alarm[1] + t_switch <= t + 1e-9 * H):
                    # the alarm sampled at t is due now: retake the circuit's last step
                    # with it, so that it switches at t (its decisions fall at step ends)
                    circ.fmu.setFMUstate(saved[0])
                    set_circuit(*saved[1:], *alarm)
                    circ.fmu.doStep(currentCommunicationPoint=t - H, communicationStepSize=H)
                    propagate()
                    mode = get_drive()[5]
                    if n % every == 0:     # the row at t holds the values just after t
                        record(n // every)
                coil.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
                i1, _q1, psi1 = get_coil_state()
                set_circuit(i1, q, psi1, *alarm)
                if can_activate and mode == 0:
                    if saved is not None:
                        circ.fmu.freeFMUstate(saved[0])
                    saved = (circ.fmu.getFMUstate(), i1, q, psi1)
                elif saved is not None:
                    circ.fmu.freeFMUstate(saved[0])
                    saved = None
                circ.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
                load.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
            else:
                for x in (load, det, coil, circ):
                    x.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
            propagate()
            x_max = max(x_max, get_x()[0])
            done = n + 1
            if done % every == 0:
                record(done // every)
            if progress is not None and done - last_report >= max(1, n_steps // 200):
                last_report = done
                progress(done / n_steps)
    except KeyboardInterrupt:
        interrupted = True
    if saved is not None:
        circ.fmu.freeFMUstate(saved[0])
    rows = done // every + 1
    time, data = time[:rows], data[:rows]
    columns = {nm: data[:, j] for j, nm in enumerate(names)}
    summary = _summary(sc, columns, x_max, interrupted, done * H)
    if progress is not None and not interrupted:
        progress(1.0)
    return RunResult(time, columns, summary, _events(time, columns))


def _when(v):
    return None if v is None or v < 0 or not math.isfinite(v) else float(v)


def _summary(sc, c, x_max, interrupted, t_end) -> dict:
    circ, coil, run = sc["circuit"], sc["coil"], sc["run"]
    i_sb = circ["V_sup"] / (coil["R_c"] + circ["Z_x"])
    mu_A = 4e-7 * math.pi * coil["A_eq"]
    phi_sb = coil["N"] * i_sb * mu_A / (coil["l"] + coil["x0"])
    alarm = bool(c["detector.alarm"][-1])
    return {
        "t_detect": _when(c["detector.t_alarm"][-1]) if alarm else None,
        "t_activate": _when(c["circuit.t_act"][-1]),
        "t_safe": _when(c["circuit.t_restore"][-1]),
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
        "seed": run["seed"],
        "interrupted": interrupted,
        "t_end": t_end,
    }


def _events(time, c) -> list:
    """Mode changes and the alarm, as (time, text)."""
    ev = []
    ta = c["detector.t_alarm"][-1]
    if c["detector.alarm"][-1] > 0.5 and ta >= 0:
        ev.append((float(ta), "alarm"))
    for key, what in (("circuit.t_act", "activation"), ("circuit.t_restore", "restoration")):
        v = c[key][-1]
        if v >= 0:
            ev.append((float(v), what))
    return sorted(ev)
