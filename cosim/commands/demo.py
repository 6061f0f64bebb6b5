"""``selfsense demo``: the UL 1034 dynamic test at 35 in, laminated against solid armature,
as an FMI 2.0 co-simulation of the lock FMUs.

Builds the FMUs if needed (``build/fmus``, cached by source hash), runs
``data/scenarios/ul1034_35in.toml`` (laminated: no eddy cells) and
``ul1034_35in_solid.toml`` (solid: four eddy cells fitted to the FEM transient of the
solid armature, ``data/calibration/fem_solid.toml``), prints a comparison table with the
energy report and writes each run's results, summary and plots plus a comparison plot
under ``build/demo/``.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["register", "run", "DEMO_SCENARIOS", "ramp_time"]

DEMO_SCENARIOS = (("laminated", "ul1034_35in"), ("solid", "ul1034_35in_solid"))
I_N = 0.220  # nominal current of Table 6.1, A


def register(sub) -> None:
    p = sub.add_parser(
        "demo",
        help="run the main job: UL 1034 at 35 in, laminated vs solid armature "
        "(co-simulation), table and plots",
        description=__doc__,
    )
    p.add_argument("--out", default="build/demo", help="output folder (default build/demo)")
    p.add_argument("--fmus", default="build/fmus", help="folder of the FMUs (built there if needed)")
    p.set_defaults(func=run)


def ramp_time(time, i, t_from, level=I_N):
    """Time from ``t_from`` until the current first reaches ``level`` (s, or None)."""
    import numpy as np

    time, i = np.asarray(time), np.asarray(i)
    k = np.nonzero((time >= t_from - 1e-12) & (i >= level))[0]
    return None if t_from is None or k.size == 0 else float(time[k[0]] - t_from)


def _compare_plot(runs, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..results import save_figure

    fig, axes = plt.subplots(4, 1, figsize=(7, 9), sharex=True)
    for label, res in runs:
        t = res.time * 1e3
        c = res.columns
        axes[0].plot(t, c["load.F_ex"], label=label)
        axes[1].plot(t, c["coil.x"] * 1e3, label=label)
        axes[2].plot(t, c["coil.i"] * 1e3, label=label)
        axes[3].plot(t, c["coil.V_sens"], label=label)
    for ax, lab in zip(axes, ("F_ex (N)", "x (mm)", "i (mA)", "V_sens (V)")):
        ax.set_ylabel(lab)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    axes[-1].set_xlabel("time (ms)")
    axes[0].set_title("UL 1034 at 35 in: laminated vs solid armature (co-simulation, lumped)")
    save_figure(fig, path)


def run(args) -> int:
    from ..lumped.energy import format_energy
    from ..outdir import check_out
    from ..scenario import load_scenario
    from ..summary_text import format_value
    from ..thesis_data import DATA
    from .run import ensure_fmus, execute

    out = check_out(Path(args.out))
    fmus = ensure_fmus(args.fmus, build=True)
    print(
        "selfsense demo: UL 1034 dynamic test at 35 in, FMI 2.0 co-simulation of the lock FMUs "
        "(lumped coil; the solid armature's eddy cells are fitted to the FEM, "
        "data/calibration/fem_solid.toml)"
    )
    runs, rows = [], []
    for label, name in DEMO_SCENARIOS:
        path = DATA / "scenarios" / f"{name}.toml"
        sc = load_scenario(path)
        res = execute(sc, str(path), out / name, fmus, title=f"{sc['meta']['title']} (co-simulation)")
        s = res.summary
        s["t_ramp_to_i_n"] = ramp_time(res.time, res.columns["coil.i"], s["t_activate"])
        runs.append((label, res))
        rows.append((label, s))
    _compare_plot(runs, out / "ul1034_laminated_vs_solid.png")
    keys = ("t_detect", "t_activate", "t_safe", "x_max", "held", "t_ramp_to_i_n", "E_supply")
    print(f"{'armature':<10}" + "".join(f"{k:>15}" for k in keys) + f"{'E_activation':>15}")
    for label, s in rows:
        fmt = {k: format_value(k if k != "t_ramp_to_i_n" else "t_safe", s[k]) for k in keys}
        e = s["energy"]["E_activation"]
        print(
            f"{label:<10}"
            + "".join(f"{fmt[k]:>15}" for k in keys)
            + f"{('-' if e is None else f'{e:.3f} J'):>15}"
        )
    print("thesis (Fig 6.12): the current reaches i_n = 220 mA about 20 ms after activation at 35 in")
    print("energy (laminated run):")
    print(format_energy(rows[0][1]["energy"]))
    print(f"results, summaries and plots in {out}/<scenario>/ and {out}/ul1034_laminated_vs_solid.png")
    return 0
