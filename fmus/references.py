"""The reference run of each model (``fmus/models/<name>/reference.csv``).

Each model README describes its run; :func:`reference_run` performs it with
``fmpy.simulate_fmu`` and ``python -m fmus.references BUILD_DIR`` rewrites the CSVs.
They are regression baselines of the FMUs (the physics is checked against analytic and
independent oracles in ``tests/fmus``); the tests compare a fresh run with a tolerance
band.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np

from .spec import MODELS_DIR

__all__ = ["RUNS", "reference_run", "write_reference", "read_reference"]


def _circuit_inputs(t):
    i = 0.02 + 10.0 * np.maximum(0.0, t - 0.008)
    q = 0.02 * t + 5.0 * np.maximum(0.0, t - 0.008) ** 2
    alarm = t >= 0.005 - 1e-12
    return {"i": i, "q": q, "alarm": alarm, "t_alarm": np.where(alarm, 0.005, -1.0)}


def _detector_inputs(t):
    return {"V_sens": np.where(t < 0.1 - 1e-12, 2.8, 2.75)}


def _plant_inputs(t):  # torques held over each 1 ms step
    return {
        "u1": 0.05 * np.sin(2 * np.pi * t),
        "u2": -0.02 * np.ones_like(t),
        "u3": 0.005 * np.cos(5 * t),
        "u4": 0.001 * np.ones_like(t),
    }


def _controller_inputs(t):  # a synthetic reach from q0 of Section 4.2 toward its q_d
    q0, qd = np.radians([80, 40, 50, 70]), np.radians([100, 60, 70, 80])
    s = np.minimum(t / 0.5, 1.0)[:, None]
    q = q0 + (qd - q0) * s * s * (3 - 2 * s)
    rate = (qd - q0) * 6 * s * (1 - s) / 0.5
    out = {f"q{k + 1}": q[:, k] for k in range(4)}
    out.update({f"qd{k + 1}": rate[:, k] for k in range(4)})
    return out


RUNS: dict[str, dict[str, Any]] = {
    "coil": dict(
        stop=0.02,
        step=1e-4,
        params={"n_e": 2, "R_e[1]": 2e7, "R_e[2]": 5e7, "G_e[1]": 3e3, "G_e[2]": 1e4},
        inputs=lambda t: {
            "V_th": np.full_like(t, 12.0),
            "R_th": np.full_like(t, 500.0),
            "F_ex": np.full_like(t, 120.0),
        },
        outputs=["i", "V_sens", "x", "v", "f_m", "phi", "x_eddy", "W_mag", "P_eddy", "q"],
    ),
    "circuit": dict(
        stop=0.02,
        step=1e-4,
        params={"activation": 1, "t_switch": 0.002, "i_safe": 0.05},
        inputs=_circuit_inputs,
        outputs=["V_th", "R_th", "mode", "P_supply", "E_supply"],
    ),
    "detector": dict(
        stop=0.2,
        step=1e-3,
        params={
            "method": 1,
            "T_s": 1e-3,
            "M": 20,
            "h": 10.0,
            "noise_sigma": 0.05,
            "seed": 7,
            "n_learn": 50,
            "learn_sigma": True,
        },
        inputs=_detector_inputs,
        outputs=["y", "g", "alarm", "t_alarm"],
    ),
    "load": dict(
        stop=0.05,
        step=1e-4,
        params={"kind": 3, "t_start": 0.002},
        inputs=None,
        outputs=["F_ex", "delta", "ddelta", "F_buffer", "E_ram"],
    ),
    "arm_plant": dict(
        stop=1.0,
        step=1e-3,
        params={"d[1]": 1.0, "d[2]": 0.9, "d[3]": 0.8, "d[4]": 0.7},
        inputs=_plant_inputs,
        outputs=["q1", "q2", "q3", "q4", "x_e", "y_e"],
    ),
    "arm_controller": dict(
        stop=0.5,
        step=1e-2,
        params={},
        inputs=_controller_inputs,
        outputs=["u1", "u2", "u3", "u4", "n_updates"],
    ),
}


def reference_run(name: str, fmu) -> tuple[np.ndarray, dict]:
    """Run the reference case of ``name`` on the FMU file ``fmu``; (time, {output: array}).

    Parameters
    ----------
    name : str
        Model name, a key of :data:`RUNS`.
    fmu : str or Path
        The FMU file.
    """
    from fmpy import simulate_fmu

    run = RUNS[name]
    n = int(round(run["stop"] / run["step"]))
    t = run["step"] * np.arange(n + 1)
    sig = None
    if run["inputs"]:
        cols = run["inputs"](t)
        dt = [("time", np.float64)] + [
            (k, np.bool_ if v.dtype == bool else np.float64) for k, v in cols.items()
        ]
        sig = np.zeros(len(t), dtype=dt)
        sig["time"] = t
        for k, v in cols.items():
            sig[k] = v
    res = simulate_fmu(
        str(fmu),
        stop_time=run["stop"],
        step_size=run["step"],
        output_interval=run["step"],
        start_values=run["params"],
        input=sig,
        output=run["outputs"],
    )
    return res["time"], {k: np.asarray(res[k], dtype=float) for k in run["outputs"]}


def write_reference(name: str, fmu) -> Path:
    """Rewrite ``fmus/models/<name>/reference.csv`` from a run of ``fmu``.

    Parameters
    ----------
    name : str
        Model name, a key of :data:`RUNS`.
    fmu : str or Path
        The FMU file.
    """
    t, cols = reference_run(name, fmu)
    path = MODELS_DIR / name / "reference.csv"
    data = np.column_stack([t] + [cols[k] for k in RUNS[name]["outputs"]])
    np.savetxt(
        path, data, delimiter=",", header=",".join(["time"] + RUNS[name]["outputs"]), comments="", fmt="%.12g"
    )
    return path


def read_reference(name: str) -> tuple[np.ndarray, dict]:
    """The stored reference of ``name``: (time, {output: array}).

    Parameters
    ----------
    name : str
        Model name, a key of :data:`RUNS`.
    """
    path = MODELS_DIR / name / "reference.csv"
    data = np.genfromtxt(path, delimiter=",", names=True)
    return data["time"], {k: data[k] for k in data.dtype.names or () if k != "time"}


if __name__ == "__main__":  # pragma: no cover
    from .build import ALL_MODELS, build_fmu

    out = sys.argv[1] if len(sys.argv) > 1 else "build/fmus"
    for m in sys.argv[2:] or ALL_MODELS:
        print(write_reference(m, build_fmu(m, out)))
