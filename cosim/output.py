"""Writing one run's folder: ``results.csv``, ``summary.json`` and plots (PNG)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .results import save_figure, write_results, write_summary

__all__ = ["write_run", "plot_run", "SUMMARY_UNITS"]

#: Units of the summary figures (README.md lists them too).
SUMMARY_UNITS = {
    "t_detect": "s", "t_activate": "s", "t_safe": "s", "x_max": "m", "x_final": "m",
    "held": "-", "i_sb": "A", "V_sb": "V", "P_standby": "W", "i_max": "A",
    "f_m_standby": "N", "E_supply": "J", "E_ohm": "J", "E_eddy": "J", "W_mech": "J",
    "E_spark": "J", "W_mag_change": "J", "E_capacitor_change": "J", "energy_residual": "J",
    "seed": "-", "t_end": "s", "t_ramp_to_i_n": "s", "wall_time_s": "s",
}


def plot_run(time, columns: dict, title: str, prefix: str = ""):
    """Figure of the lock's main signals (current, sensing voltage, gap, forces, mode)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    c = {k[len(prefix):] if k.startswith(prefix) else k: v for k, v in columns.items()}
    panels = [("i", "i (mA)", 1e3), ("V_sens", "V_sens (V)", 1.0), ("x", "x (mm)", 1e3),
              ("F_ex", "force (N)", 1.0), ("mode", "mode / alarm", 1.0)]
    panels = [p for p in panels if p[0] in c]
    fig, axes = plt.subplots(len(panels), 1, figsize=(7, 1.9 * len(panels) + 0.8), sharex=True,
                             squeeze=False)
    t_ms = np.asarray(time) * 1e3
    for ax, (k, lab, sc) in zip(axes[:, 0], panels):
        ax.plot(t_ms, np.asarray(c[k]) * sc, label=k)
        if k == "F_ex" and "f_m" in c:
            ax.plot(t_ms, np.minimum(np.asarray(c["f_m"]), 5 * max(1.0, np.nanmax(c["F_ex"]))),
                    label="f_m (clipped)")
            ax.legend(fontsize=8)
        if k == "mode" and "alarm" in c:
            ax.plot(t_ms, c["alarm"], "--", label="alarm")
            ax.legend(fontsize=8)
        ax.set_ylabel(lab)
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("time (ms)")
    axes[0, 0].set_title(title)
    return fig


def write_run(outdir: str | Path, time, columns: dict, summary: dict, title: str,
              plot: bool = True, prefix: str = "") -> Path:
    """Write ``results.csv``, ``summary.json`` and ``signals.png`` into ``outdir``, as a
    set (:func:`cosim.outdir.run_folder`: the folder holds this run whole or the one
    before)."""
    from .outdir import run_folder

    outdir = Path(outdir)
    with run_folder(outdir) as d:
        write_results(d / "results.csv", time, columns)
        write_summary(d / "summary.json", summary)
        if plot:
            save_figure(plot_run(time, columns, title, prefix), d / "signals.png")
    return outdir
