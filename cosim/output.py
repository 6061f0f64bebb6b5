"""Writing one run's folder: ``results.csv``, ``summary.json`` and plots (PNG)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .results import save_figure, write_results, write_summary

__all__ = ["write_run", "plot_run", "run_title", "SUMMARY_UNITS"]

#: Units of the summary figures (README.md lists them too).
SUMMARY_UNITS = {
    "t_detect": "s",
    "t_activate": "s",
    "t_safe": "s",
    "restore_cause": "-",
    "x_max": "m",
    "x_final": "m",
    "held": "-",
    "i_sb": "A",
    "V_sb": "V",
    "P_standby": "W",
    "i_max": "A",
    "f_m_standby": "N",
    "E_supply": "J",
    "E_ohm": "J",
    "E_eddy": "J",
    "W_mech": "J",
    "E_spark": "J",
    "W_mag_change": "J",
    "E_capacitor_change": "J",
    "E_suppression": "J",
    "energy_residual": "J",
    "seed": "-",
    "t_end": "s",
    "t_ramp_to_i_n": "s",
    "t_ramp_i_n": "s",
    "t_force_hold": "s",
    "i_n": "A",
    "wall_time_s": "s",
}


def plot_run(time, columns: dict, title: str, prefix: str = ""):
    """Figure of the lock's main signals (current, sensing voltage, gap, forces, mode).

    The force panel clips the magnetic attraction ``f_m`` at five times the largest
    external force (it is hundreds of times larger during activation) and says so; the
    mode panel names the modes (0 stand-by, 1 activation, 2 restoration).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    c = {k[len(prefix) :] if k.startswith(prefix) else k: v for k, v in columns.items()}
    panels = [
        ("i", "i (mA)", 1e3),
        ("V_sens", "V_sens (V)", 1.0),
        ("x", "x (mm)", 1e3),
        ("F_ex", "force (N)", 1.0),
        ("mode", "mode", 1.0),
    ]
    panels = [p for p in panels if p[0] in c]
    if "V_sens" in c and "mode" in c and np.any(np.asarray(c["mode"]) > 0):
        # activation drives V_sens far above stand-by: a panel of the stand-by part shows the dip
        c = dict(c, V_sens_standby=np.where(np.asarray(c["mode"]) == 0, c["V_sens"], np.nan))
        panels.insert(2, ("V_sens_standby", "V_sens, stand-by (V)", 1.0))
    fig, axes = plt.subplots(
        len(panels), 1, figsize=(7, 1.9 * len(panels) + 0.8), sharex=True, squeeze=False, layout="constrained"
    )
    t_ms = np.asarray(time) * 1e3
    for ax, (k, lab, sc) in zip(axes[:, 0], panels):
        ax.plot(t_ms, np.asarray(c[k]) * sc, label=k)
        if k == "F_ex" and "f_m" in c:
            cap = 5 * max(1.0, float(np.nanmax(c["F_ex"])))
            f_m = np.asarray(c["f_m"])
            clipped = bool(np.nanmax(f_m) > cap)
            ax.plot(t_ms, np.minimum(f_m, cap), label=f"f_m (clipped at {cap:.4g} N)" if clipped else "f_m")
            ax.legend(fontsize=8)
        if k == "mode":
            ax.set_yticks([0, 1, 2], ["stand-by", "activation", "restoration"])
            ax.set_ylim(-0.3, 2.3)
            if "alarm" in c:
                a = np.asarray(c["alarm"]) > 0.5
                if a.any():
                    ax.axvline(t_ms[np.argmax(a)], color="C3", ls="--", label="alarm")
                    ax.legend(fontsize=8)
        ax.set_ylabel(lab)
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("time (ms)")
    axes[0, 0].set_title(title, fontsize=10)
    return fig


def run_title(name: str, overrides=()) -> str:
    """A plot title: the scenario's title or name, and the ``--set`` overrides applied.

    Examples
    --------
    >>> run_title("UL 1034", ["load.F=80", "circuit.V_up=60"])
    'UL 1034 (--set load.F=80, circuit.V_up=60)'
    """
    return f"{name} (--set {', '.join(overrides)})" if overrides else name


def write_run(
    outdir: str | Path,
    time,
    columns: dict,
    summary: dict,
    title: str,
    plot: bool = True,
    prefix: str = "",
    export=(),
) -> Path:
    """Write ``results.csv`` (with its units sidecar and the ``export`` formats, see
    :func:`cosim.results.write_results`), ``summary.json`` and ``signals.png`` into
    ``outdir``, as a set (:func:`cosim.outdir.run_folder`: the folder holds this run whole
    or the one before)."""
    from .outdir import run_folder

    outdir = Path(outdir)
    with run_folder(outdir) as d:
        write_results(d / "results.csv", time, columns, export)
        write_summary(d / "summary.json", summary)
        if plot:
            save_figure(plot_run(time, columns, title, prefix), d / "signals.png")
    return outdir
