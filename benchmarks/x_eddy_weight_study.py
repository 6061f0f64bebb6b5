"""The x_eddy weight of ``selfsense calibrate`` against every held-out profile.

For each armature and weight ``W`` the cells are refitted on the three training runs of
the partial calibration as the weight was chosen on them (the FEM at its 5e-5 s step,
written every 1e-4 s; the shipped calibrations train at 1.25e-5 s, written every 5e-5 s,
and the solid one adds three held 95 V runs, docs/validation.md "Step-converged training"
and "Held 95 V activations as training"): ``selfsense calibrate
data/fem/cases/default.toml --motion training_motion.toml --motion training_activation.toml
--set materials.armature=<armature> --set mesh.h_skin=1e-4 --set solver.step=5e-5 --set
run.output_interval=1e-4 --cell-flux armature --cells N --x-eddy-weight W``, into a
scratch folder, and compared with the FEM on every profile of ``selfsense validate``
(table + the refitted cells, replay and coupled). One line per fit: the cell count, the
fastest time constant, the recoveries' x_eddy at 8 / 12 / 16 ms (replay), the largest
V_sens RMS / dip and the rows that miss a bound. The table is in
docs/validation.md, "The x_eddy weight" (about 1.5 min a fit on the loaded 2-core machine).

    python benchmarks/x_eddy_weight_study.py [--armature partial] [--weights 0 0.3 1 3] [--cells 6]
"""

import argparse
import tempfile
import time
from pathlib import Path

from cosim.calibrate_case import calibrate_case
from cosim.validate import validate_profile
from cosim.validate_profiles import PROFILES

__all__ = ["refit", "study_row"]

ROOT = Path(__file__).resolve().parents[1]
CASES = ROOT / "data" / "fem" / "cases"
RECOVERIES = ("recovery_8ms", "recovery_12ms", "recovery_16ms")


def refit(armature: str, weight: float, cells: int, out: Path):
    """The cells of ``armature`` refitted with the x_eddy weight ``weight`` on the three
    training runs (the partial calibration's command as the weight was chosen on it, into
    ``out``); the :class:`cosim.calibrate_case.CaseCalibration`."""
    over = [
        f"materials.armature={armature}",
        "mesh.h_skin=1e-4",
        "solver.step=5e-5",
        "run.output_interval=1e-4",
    ]
    motion = [str(CASES / "training_motion.toml"), str(CASES / "training_activation.toml")]
    return calibrate_case(
        str(CASES / "default.toml"),
        str(out / f"fem_{armature}.toml"),
        over,
        max_cells=cells,
        motion=motion,
        cell_flux="armature",
        x_eddy_weight=weight,
    )


def study_row(armature: str, cells_path: Path) -> dict:
    """Every profile of the armature with the cells of ``cells_path``: ``{"x_eddy": [the
    recoveries' replay x_eddy / peak], "V_max": the largest V_sens RMS / dip, "misses":
    [(profile, mode), ...]}``."""
    xe, v_max, misses = {}, 0.0, []
    for name, prof in PROFILES.items():
        if armature not in prof.variants:
            continue
        for r in validate_profile(name, armature, ("table+cells",), cells=cells_path):
            v_max = max(v_max, r.metrics["V_rms_over_dip"])
            if r.mode == "replay" and name in RECOVERIES:
                xe[name] = r.metrics["x_eddy_over_peak"]
            if not r.passed():
                misses.append((name, r.mode))
    return {"x_eddy": [xe[n] for n in RECOVERIES], "V_max": v_max, "misses": misses}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--armature", default="partial", choices=("partial", "solid"))
    ap.add_argument("--weights", type=float, nargs="+", default=[0.0, 0.3, 1.0, 3.0])
    ap.add_argument("--cells", type=int, default=6, help="most cells tried (the shipped files: 6)")
    args = ap.parse_args()
    print(
        f"{args.armature}, cells <= {args.cells}: "
        "W | n | fastest tau | recoveries' x_eddy (replay) | max V_rms/dip | misses"
    )
    for w in args.weights:
        t0 = time.perf_counter()
        with tempfile.TemporaryDirectory() as tmp:
            cal = refit(args.armature, w, args.cells, Path(tmp))
            row = study_row(args.armature, cal.path)
        xe = " / ".join(f"{100 * v:.1f}" for v in row["x_eddy"])
        miss = ", ".join(f"{p} {m}" for p, m in row["misses"]) or "none"
        print(
            f"  {w:g} | {cal.n_cells} | {1e6 * min(cal.fit.tau):.0f} us | {xe} % | "
            f"{100 * row['V_max']:.2f} % | {miss}  ({time.perf_counter() - t0:.0f} s)",
            flush=True,
        )


if __name__ == "__main__":
    main()
