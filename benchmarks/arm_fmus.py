"""Cost of the arm FMUs: doStep of arm_controller (JT, ICMAR, IDMAR) and arm_plant in a
plain C master, and the Chapter 4 reach (data/arm/ch4_icmar.toml) co-simulated from the
two FMUs against the Python reference (``selfsense arm run``), as ratios measured in one
run.

Run: PYTHONPATH=. python benchmarks/arm_fmus.py [--repeat 3]

The reach goes through the generic master of cosim (``run_case(case, engine="fmu")``,
what ``selfsense run CASE.toml`` runs: H = 0.25 ms, input and output derivatives, 1e-7 rad
from the reference) and, for comparison, through the small FMPy master of
tests/fmus/arm_master.py with input derivatives at H = 1 ms (1e-6 rad) and with held
inputs at H = 0.25 ms (first order, 1e-4 rad).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE.parent / "tests" / "fmus"))  # the arm master lives with the tests

from _timing import best_of  # noqa: E402
from fmus_step_cost import c_master  # noqa: E402

from fmus.build import ARM_MODELS, build_all, describe  # noqa: E402
from fmus.spec import load_spec  # noqa: E402

H = 1e-3
# label: (model, Integer parameters, steps); default start values otherwise (Table 2.3
# arm, Section 4.2 gains, inputs held at q0; the plant at rest with the damping of 4.2)
CASES = {
    "controller jt": ("arm_controller", {"controller": 1}, 20000),
    "controller icmar": ("arm_controller", {"controller": 4}, 2500),
    "controller idmar": ("arm_controller", {"controller": 5}, 2500),
    "plant (4 links)": ("arm_plant", {}, 2500),
}


def c_step_ns(exe, fmu, name, ints, steps, repeat, reals=None):
    from fmpy import extract, read_model_description

    spec = load_spec(name)
    md = read_model_description(str(fmu))
    unzip = extract(str(fmu))
    so = Path(unzip) / "binaries" / "linux64" / f"{name}.so"
    cli = [f"I:{spec.by_name(k).vr}={v}" for k, v in ints.items()]
    cli += [f"R:{spec.by_name(k).vr}={v}" for k, v in (reals or {}).items()]
    runs = [
        subprocess.run(
            [str(exe), str(so), md.guid, (Path(unzip) / "resources").as_uri(), str(steps), str(H), *cli],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.split()
        for _ in range(repeat)
    ]
    return min(float(r[0]) for r in runs)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="repetitions; the fastest is reported")
    args = ap.parse_args(argv)
    from arm_master import cosimulate_arm

    from cosim.arm_case import DATA, load_case, run_case
    from cosim.arm_system import system_from_case

    with tempfile.TemporaryDirectory() as tmp:
        fmus = build_all(Path(tmp) / "fmus", names=ARM_MODELS)
        exe = c_master(tmp)
        print(
            f"# {describe()}; communication step {H} s; best of {args.repeat}; machine shared with other jobs"
        )
        print(f"{'case':18s} {'steps':>6s} {'C doStep us':>12s}")
        jt = None
        for label, (name, ints, steps) in CASES.items():
            reals = {"d[1]": 1.0, "d[2]": 0.9, "d[3]": 0.8, "d[4]": 0.7} if name == "arm_plant" else None
            us = 1e-3 * c_step_ns(exe, fmus[name], name, ints, steps, args.repeat, reals)
            jt = us if jt is None else jt
            print(f"{label:18s} {steps:6d} {us:12.2f}   ({us / jt:.1f} x jt)")
        case = load_case(DATA / "arm" / "ch4_icmar.toml")
        system = system_from_case(case)
        t_py = best_of(lambda: run_case(case), args.repeat)
        t_gen = best_of(lambda: run_case(case, "fmu", Path(tmp) / "fmus"), args.repeat)
        t_der = best_of(lambda: cosimulate_arm(fmus, system, 1e-3, derivatives=True), args.repeat)
        t_held = best_of(lambda: cosimulate_arm(fmus, system, 2.5e-4), args.repeat)
        print(f"\nChapter 4 reach (ch4_icmar, 2.5 s): Python reference {t_py:.2f} s")
        print(f"  FMUs, generic master, H = 0.25 ms   {t_gen:.2f} s   ratio FMU / Python {t_gen / t_py:.2f}")
        print(f"  FMUs, input derivatives, H = 1 ms   {t_der:.2f} s   ratio FMU / Python {t_der / t_py:.2f}")
        print(
            f"  FMUs, held inputs, H = 0.25 ms      {t_held:.2f} s   ratio FMU / Python {t_held / t_py:.2f}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
