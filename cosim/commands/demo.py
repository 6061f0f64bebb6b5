"""``selfsense demo``: the UL 1034 dynamic test at 35 in, laminated against solid armature,
as an FMI 2.0 co-simulation of the lock FMUs with the lumped coil from the FEM.

Builds the FMUs if needed (``build/fmus``, cached by source hash), runs
``data/scenarios/ul1034_35in_table.toml`` (laminated: the FEM's static table
``data/fem/tables_linear.csv``, no eddy cells) and ``ul1034_35in_solid_table.toml``
(solid: the same table and four eddy cells fitted to the FEM transient of the solid
armature, ``data/calibration/fem_solid.toml``), prints for each run the stand-by dip, the
alarm, the activation, the restoration and the verdict, a comparison table with the
energy report, and writes each run's results, summary and plots plus a comparison plot
under ``build/demo/``. The analytic-law twins (``ul1034_35in.toml``,
``ul1034_35in_solid.toml``) stay for the thesis's figures (``coil.model = "analytic"``).
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["register", "run", "DEMO_SCENARIOS", "ramp_time", "standby_dip", "verdict", "compare_figure"]

DEMO_SCENARIOS = (("laminated", "ul1034_35in_table"), ("solid", "ul1034_35in_solid_table"))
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


def standby_dip(time, v_sens, mode, v_sb, t_until=None):
    """Largest drop of V_sens below the stand-by level while the circuit is in stand-by.

    Parameters
    ----------
    time, v_sens, mode : array_like
        Time (s), sensing voltage (V) and circuit mode (0 = stand-by) of a run.
    v_sb : float
        Stand-by level of V_sens, V.
    t_until : float, optional
        Only samples up to this time, s (the alarm: the dip the detector saw).

    Returns
    -------
    float
        ``v_sb - min(V_sens)`` over the stand-by samples, V (0 if there are none).
    """
    import numpy as np

    time, v, mode = (np.asarray(a, dtype=float) for a in (time, v_sens, mode))
    keep = (mode == 0) & (time <= (np.inf if t_until is None else t_until + 1e-12))
    return float(max(0.0, v_sb - v[keep].min())) if keep.any() else 0.0


def verdict(label, s, dip, threshold=None, g_alarm=None):
    """One line of what a demo run showed: the dip, the alarm, the activation, the
    restoration and whether the lock held.

    Parameters
    ----------
    label : str
        Name of the run (armature).
    s : dict
        Run summary (``t_detect``, ``t_activate``, ``t_safe``, ``restore_cause``,
        ``x_max``, ``held``; s and m).
    dip : float
        Stand-by dip of V_sens up to the alarm, V (:func:`standby_dip`).
    threshold : float, optional
        The threshold detector's alarm level below V_sb, V.
    g_alarm : float, optional
        The detector's statistic (drop below its learned level, noise included) at the
        alarm sample, V.

    Returns
    -------
    str
    """

    def ms(t):
        return "never" if t is None else f"at {t * 1e3:.1f} ms"

    seen = "" if g_alarm is None else f", the detector's sample {g_alarm * 1e3:.0f} mV"
    level = "" if threshold is None else f" (alarm level {threshold * 1e3:g} mV)"
    rest = ms(s["t_safe"]) + (" (fallback t_act_max)" if s.get("restore_cause") == "t_act_max" else "")
    end = (
        "HELD: the 35 in test passes"
        if s["held"]
        else "NOT HELD: the armature left the pole face, the 35 in test fails"
    )
    return (
        f"{label}: V_sens dip {dip * 1e3:.0f} mV{seen}{level}, alarm {ms(s['t_detect'])}, "
        f"activation {ms(s['t_activate'])}, restoration {rest}, x_max {s['x_max'] * 1e3:.3g} mm: {end}"
    )


def compare_figure(runs, threshold=None):
    """The demo's comparison figure: F_ex, x, i and V_sens of each run against time, and
    a zoom on the stand-by dip of V_sens that triggers the alarm, with the alarm level.

    Parameters
    ----------
    runs : list of (str, result)
        Label and co-simulation result (``time``, ``columns`` with ``load.F_ex``,
        ``coil.x``, ``coil.i``, ``coil.V_sens``, ``circuit.mode``; ``summary`` with
        ``V_sb`` and ``t_detect``, s).
    threshold : float, optional
        The threshold detector's drop below V_sb that raises the alarm, V (drawn as the
        level ``V_sb - threshold``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig = plt.figure(figsize=(7, 11), layout="constrained")
    grid = fig.add_gridspec(5, 1)
    axes = [fig.add_subplot(grid[0])]
    axes += [fig.add_subplot(grid[k], sharex=axes[0]) for k in (1, 2, 3)]
    zoom = fig.add_subplot(grid[4])
    t_det = []
    for k, (label, res) in enumerate(runs):
        t, c, s = res.time * 1e3, res.columns, res.summary
        axes[0].plot(t, c["load.F_ex"], label=label)
        axes[1].plot(t, c["coil.x"] * 1e3, label=label)
        axes[2].plot(t, c["coil.i"] * 1e3, label=label)
        axes[3].plot(t, c["coil.V_sens"], label=label)
        standby = np.where(np.asarray(c["circuit.mode"]) == 0, c["coil.V_sens"], np.nan)
        zoom.plot(t, standby, color=f"C{k}", label=label)
        if s.get("t_detect") is not None:
            t_det.append(s["t_detect"] * 1e3)
            zoom.axvline(t_det[-1], color=f"C{k}", ls="--", lw=1, label=f"alarm ({label})")
    for ax, lab in zip(axes, ("F_ex (N)", "x (mm)", "i (mA)", "V_sens (V)")):
        ax.set_ylabel(lab)
    axes[3].set_xlabel("time (ms)")
    v_sb = runs[0][1].summary.get("V_sb")
    if threshold is not None and v_sb is not None:
        zoom.axhline(v_sb - threshold, color="k", ls=":", lw=1, label=f"V_sb - {threshold * 1e3:g} mV")
    if t_det:  # from 10 ms before the first alarm to 5 ms after the last
        zoom.set_xlim(min(t_det) - 10.0, max(t_det) + 5.0)
    zoom.set_ylabel("V_sens, stand-by dip (V)")
    zoom.set_xlabel("time (ms)")
    zoom.set_title("the stand-by dip that raises the alarm (zoom)", fontsize=9)
    for ax in axes + [zoom]:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    axes[0].set_title("UL 1034 at 35 in: laminated vs solid armature (co-simulation, FEM table coil)")
    _fit_y(zoom)
    return fig


def _fit_y(ax) -> None:
    """Scale the y-axis of ``ax`` to its lines' data inside the x-limits."""
    import numpy as np

    lo, hi = ax.get_xlim()
    ys = []
    for ln in ax.get_lines():
        x, y = (np.asarray(v, dtype=float) for v in ln.get_data())
        if x.size > 2:  # data, not the reference lines
            ys.append(y[(x >= lo) & (x <= hi)])
    for ln in ax.get_lines():
        x, y = (np.asarray(v, dtype=float) for v in ln.get_data())
        if x.size == 2 and y[0] == y[1]:  # a level (axhline): keep it in view
            ys.append(y[:1])
    v = np.concatenate(ys) if ys else np.array([])
    v = v[np.isfinite(v)]
    if v.size:
        pad = 0.1 * (v.max() - v.min() or 1e-3)
        ax.set_ylim(v.min() - pad, v.max() + pad)


def _design_line(sc) -> str:
    """The lock's design values of a demo scenario: stand-by current, activation, door."""
    c = sc["circuit"]
    i_sb = c["V_sup"] / (sc["coil"]["R_c"] + c["Z_x"])
    return (
        f"i_sb {i_sb * 1e3:.0f} mA, {c['activation']} activation at V_up {c['V_up']:g} V, "
        f"door mass at the lock {sc['coil']['m_door']:g} kg (choice measured: docs/thesis-notes.md, "
        '"The demo on the table coil")'
    )


def _verdict_of(label, res, threshold):
    """:func:`verdict` of a co-simulation result (columns of the lock FMUs)."""
    import numpy as np

    c, s = res.columns, res.summary
    dip = standby_dip(res.time, c["coil.V_sens"], c["circuit.mode"], s["V_sb"], s["t_detect"])
    g = None
    if s["t_detect"] is not None:
        g = float(np.asarray(c["detector.g"])[np.searchsorted(res.time, s["t_detect"] - 1e-12)])
    return verdict(label, s, dip, threshold, g)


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
        "(lumped coil from the FEM: static table data/fem/tables_linear.csv; the solid "
        "armature's eddy cells fitted to the FEM, data/calibration/fem_solid.toml)"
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
    from ..results import save_figure

    det = sc["detector"]
    threshold = det["threshold"] if det["method"] == "threshold" else None
    print(_design_line(sc))
    for label, res in runs:
        print(_verdict_of(label, res, threshold))
    save_figure(compare_figure(runs, threshold), out / "ul1034_laminated_vs_solid.png")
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
