"""Cost of one doStep per FMU: in a plain C master (dlopen) and as an FMPy round trip.

Run: PYTHONPATH=. python benchmarks/fmus_step_cost.py [--steps 20000]
Prints, per case, ns per fmi2DoStep in a C master (best of --repeat runs), ns per
fmi2GetFMUstate + fmi2SetFMUstate pair, and us per FMPy round trip (setReal inputs,
doStep, getReal of all Real outputs through fmpy.fmi2.FMU2Slave), with their ratio,
measured in the same run. Communication step 1e-4 s.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from fmus.build import CFLAGS, build_all, compiler, describe
from fmus.spec import load_spec

HERE = Path(__file__).parent
H = 1e-4
EDDY = {"n_e": 2, "R_e[1]": 2e7, "R_e[2]": 5e7, "G_e[1]": 3e3, "G_e[2]": 1e4}
CASES = {  # label: (model, parameters, constant inputs, steps): representative runs
    "coil held": ("coil", EDDY, {"V_th": 12.0, "R_th": 500.0, "F_ex": 0.0}, 20000),
    "coil flight": ("coil", EDDY, {"V_th": 12.0, "R_th": 500.0, "F_ex": 120.0}, 200),  # 20 ms, gap to 15 mm
    "circuit": ("circuit", {}, {"i": 0.02, "q": 0.0}, 20000),
    "detector": ("detector", {"T_s": 1e-4, "M": 20, "noise_sigma": 0.01}, {"V_sens": 2.8}, 20000),
    "load ram": ("load", {"kind": 3, "t_start": 0.0}, {}, 400),  # the 40 ms impact
}


def c_master(tmp):
    exe = Path(tmp) / "fmus_master"
    src = Path(__file__).parents[1] / "fmus" / "runtime"
    subprocess.run(
        [
            compiler(),
            *CFLAGS,
            "-D_GNU_SOURCE",
            f"-I{src}",
            str(HERE / "fmus_master.c"),
            "-o",
            str(exe),
            "-ldl",
        ],
        check=True,
    )
    return exe


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="repetitions of the C run; the fastest is reported")
    args = ap.parse_args(argv)
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    with tempfile.TemporaryDirectory() as tmp:
        fmus = build_all(Path(tmp) / "fmus")
        exe = c_master(tmp)
        print(f"# {describe()}; communication step {H} s; best of {args.repeat}")
        print(
            f"{'case':12s} {'steps':>6s} {'C doStep ns':>12s} {'state get+set ns':>17s} "
            f"{'FMPy round trip us':>19s} {'ratio':>7s}"
        )
        for label, (name, params, inputs, steps) in CASES.items():
            spec = load_spec(name)
            md = read_model_description(str(fmus[name]))
            unzip = extract(str(fmus[name]))
            so = Path(unzip) / "binaries" / "linux64" / f"{name}.so"
            vals = {**params, **inputs}
            cli = [
                f"{'R' if spec.by_name(k).type == 'Real' else 'I'}:{spec.by_name(k).vr}={v}"
                for k, v in vals.items()
            ]
            runs = [
                subprocess.run(
                    [
                        str(exe),
                        str(so),
                        md.guid,
                        (Path(unzip) / "resources").as_uri(),
                        str(steps),
                        str(H),
                        *cli,
                    ],
                    capture_output=True,
                    text=True,
                    check=True,
                ).stdout.split()
                for _ in range(args.repeat)
            ]
            c_ns, state_ns = min(float(r[0]) for r in runs), min(float(r[1]) for r in runs)
            # FMPy round trip
            s = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=name, instanceName="b")
            s.instantiate()
            s.setupExperiment(startTime=0.0)
            for k, v in params.items():
                (s.setReal if spec.by_name(k).type == "Real" else s.setInteger)([spec.by_name(k).vr], [v])
            s.enterInitializationMode()
            s.exitInitializationMode()
            in_vr = [spec.by_name(k).vr for k in inputs]
            in_val = list(inputs.values())
            out_vr = [v.vr for v in spec.variables if v.causality == "output" and v.type == "Real"]
            t0 = time.perf_counter()  # the same trajectory as in C, once
            for k in range(steps):
                if in_vr:
                    s.setReal(in_vr, in_val)
                s.doStep(k * H, H)
                s.getReal(out_vr)
            rt_us = 1e6 * (time.perf_counter() - t0) / steps
            s.terminate()
            s.freeInstance()
            print(
                f"{label:12s} {steps:6d} {c_ns:12.0f} {state_ns:17.0f} {rt_us:19.1f} "
                f"{1e3 * rt_us / c_ns:7.1f}"
            )
    return 0


if __name__ == "__main__":
    np.seterr(all="raise")
    sys.exit(main())
