"""Solid/laminated ratio of the largest V_sens dip: every start, both readings, three meshes.

Run: ``PYTHONPATH=. nice python benchmarks/fem_lamination_ratio.py [OUT.json]``. Not a
timing benchmark: for each start of :data:`cosim.fem_lamination.STARTS` (the curated
cases ``data/fem/cases/separation.toml``, ``separation_contact_1100.toml``,
``separation_contact_3000.toml``, ``fall_zero_field.toml``) it runs the laminated
conductor, the solid armature on a laminated core ("armature only", Chapter 6) and the
solid armature and core ("armature + core", Chapter 5) on the meshes ``mesh.refine`` =
0, 1, 2 of :data:`cosim.fem_lamination.BASE_MESH` (h_core 2, 1, 0.5 mm; h_skin 0.25,
0.125, 0.0625 mm; time step 0.2 ms as curated), and prints the ratios with the observed
order of convergence and the Richardson limit (docs/fem.md, "Laminated against solid");
then the stand-by current against the source impedance from contact (refine 1).
``--study-only`` skips the table.
"""

from __future__ import annotations

import json
import sys
import time

from cosim import fem_lamination as fl


def main(argv: list[str]) -> None:
    t0 = time.perf_counter()

    def show(start, refine, r):
        d = r["dips"]
        print(
            f"# {start} refine {refine}: dips "
            + ", ".join(
                f"{k} {v['dip_V']:.3f} V at {v['t_dip_s'] * 1e3:.1f} ms (energy "
                f"{v['energy_rel_mismatch']:+.1e})"
                for k, v in d.items()
            )
            + f"; ({time.perf_counter() - t0:.0f} s)",
            flush=True,
        )

    t = {} if "--study-only" in argv else fl.table(progress=show)
    if t:
        print(fl.markdown(t))
    # stand-by current against source impedance, from contact, refine 1
    i_fix = 12.0 / (fl.R_C + 1100.0)
    pts = [(i, 1100.0) for i in (i_fix / 4, i_fix / 2, i_fix)] + [
        (i_fix, Z) for Z in (522.0, 1100.0, 2200.0, 4561.0)
    ]
    study = fl.source_study(pts)
    print("| i_sb (mA) | Z_x (ohm) | V_sup (V) | armature only | armature + core |")
    print("|---|---|---|---|---|")
    for r in study:
        print(
            f"| {r['i_sb'] * 1e3:.2f} | {r['Z_x']:g} | {r['V_sup']:.2f} | "
            f"{r['ratio']['armature only']:.3f} | {r['ratio']['armature + core']:.3f} |"
        )
    print(f"({time.perf_counter() - t0:.0f} s)")
    files = [a for a in argv if not a.startswith("--")]
    if files:
        with open(files[0], "w") as f:
            json.dump({"table": t, "source_study": study}, f, indent=1)


if __name__ == "__main__":
    main(sys.argv[1:])
