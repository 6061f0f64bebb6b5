"""Cost of a coil doStep with the table law against the analytic law.

Run: ``PYTHONPATH=. python benchmarks/coil_table_cost.py [--repeat 3]``. In a plain C
master (``benchmarks/fmus_master.c``, dlopen, no FMPy) it times fmi2DoStep of the coil
FMU on the same runs with the analytic law and with ``table_file`` = the shipped B-H
table (20 openings x 17 currents), two eddy cells, communication step 1e-4 s, and
prints ns per doStep and the ratio table / analytic measured in one run (best of
``--repeat``, the laws interleaved in each repetition), wall and process CPU time. The
required bound is 3x. A third law, ``armature``, is the table with the cells on the
armature's flux (``cell_flux = armature``): the table's ``psi_a`` column if it has one,
else ``psi_a = 0.9 psi`` (10 % leakage) written beside it.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import tempfile
from pathlib import Path

from fmus_step_cost import H, c_master

from fmus.build import build_all, describe
from fmus.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]
TABLE = ROOT / "data" / "fem" / "tables_bh.csv"
EDDY = {"n_e": 2, "R_e[1]": 2e7, "R_e[2]": 5e7, "G_e[1]": 3e3, "G_e[2]": 1e4}
CASES = {  # label: (constant inputs, steps)
    "held, 12 V stand-by": ({"V_th": 12.0, "R_th": 500.0, "F_ex": 0.0}, 20000),
    "pulled off, 300 N": ({"V_th": 12.0, "R_th": 500.0, "F_ex": 300.0}, 200),
    "95 V activation": ({"V_th": 95.0, "R_th": 0.0, "F_ex": 0.0}, 300),
}


def _armature_table(tmp: str) -> Path:
    """TABLE with a psi_a column (its own, or 0.9 psi)."""
    import numpy as np

    d = np.genfromtxt(TABLE, delimiter=",", names=True)
    if "psi_a" in d.dtype.names:
        return TABLE
    path = Path(tmp) / "table_psi_a.csv"
    cols = np.column_stack([d["x"], d["i"], d["psi"], 0.9 * d["psi"]])
    np.savetxt(path, cols, delimiter=",", header="x,i,psi,psi_a", comments="", fmt="%.17g")
    return path


def _args(spec, values):
    out = []
    for k, v in values.items():
        t = spec.by_name(k).type
        out.append(f"{ {'Real': 'R', 'Integer': 'I', 'String': 'S'}[t] }:{spec.by_name(k).vr}={v}")
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="repetitions; the fastest is reported")
    args = ap.parse_args(argv)
    from fmpy import extract, read_model_description

    with tempfile.TemporaryDirectory() as tmp:
        fmu = build_all(Path(tmp) / "fmus")["coil"]
        exe = c_master(tmp)
        spec = load_spec("coil")
        md = read_model_description(str(fmu))
        unzip = Path(extract(str(fmu)))
        so = unzip / "binaries" / "linux64" / "coil.so"
        laws = {
            "analytic": {},
            "table": {"table_file": str(TABLE), "table_x_ref": 1.26e-5},
            "armature": {"table_file": str(_armature_table(tmp)), "table_x_ref": 1.26e-5, "cell_flux": 1},
        }
        print(f"# {describe()}; communication step {H} s; best of {args.repeat}; the machine may be loaded")
        print(f"# load average {' '.join(f'{v:.2f}' for v in os.getloadavg())}; ns per doStep: wall (CPU)")
        print(
            f"{'case':22s} {'steps':>6s} {'analytic ns':>16s} {'table ns':>16s} {'armature ns':>16s} "
            f"{'table/an.':>12s} {'arm./an.':>12s}"
        )
        for label, (inputs, steps) in CASES.items():
            cmd = {
                law: [str(exe), str(so), md.guid, (unzip / "resources").as_uri(), str(steps), str(H)]
                + _args(spec, {**EDDY, "x0": 1.26e-5, **extra, **inputs})
                for law, extra in laws.items()
            }
            runs: dict[str, list] = {law: [] for law in laws}
            for _ in range(args.repeat):  # interleaved: the load falls on every law alike
                for law in laws:
                    out = subprocess.run(cmd[law], capture_output=True, text=True, check=True).stdout.split()
                    runs[law].append((float(out[0]), float(out[2])))
            wall = {law: min(r[0] for r in rs) for law, rs in runs.items()}
            cpu = {law: min(r[1] for r in rs) for law, rs in runs.items()}
            cells = " ".join(f"{wall[law]:8.0f} ({cpu[law]:5.0f})" for law in laws)
            ratios = " ".join(
                f"{wall[law] / wall['analytic']:5.2f} ({cpu[law] / cpu['analytic']:4.2f})"
                for law in laws
                if law != "analytic"
            )
            print(f"{label:22s} {steps:6d} {cells} {ratios}")


if __name__ == "__main__":
    main()
