"""The figures' layout check catches labels hidden behind the next panel."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from cosim.gallery.figure import Curve, FigureData, Panel, layout_problems, render_figure  # noqa: E402


def test_stacked_panels_without_layout_overlap_and_ours_do_not():
    fig, ax = plt.subplots(3, 1, figsize=(7, 8.4))  # the former layout: no layout engine
    for a in ax:
        a.plot([0, 1], [0, 1])
        a.set_xlabel("time (s)")
    assert any("time (s)" in p for p in layout_problems(fig))
    plt.close(fig)
    data = FigureData(
        "9.9",
        "t",
        "time",
        "time (s)",
        [Curve("a", [0, 1], {"y": [0, 1], "z": [1, 0]})],
        [Panel("y", "y (V)"), Panel("z", "z (A)"), Panel("y", "y again (V)")],
    )
    fig = render_figure(data)
    assert layout_problems(fig) == []
    plt.close(fig)


def test_signals_plot_names_the_modes_and_shows_the_standby_dip():
    import numpy as np

    from cosim.output import plot_run

    t = np.linspace(0, 0.1, 101)
    mode = (t > 0.05).astype(float)
    cols = {
        "i": t,
        "V_sens": np.where(mode > 0, 95.0, 2.7 - t),
        "x": 0 * t,
        "F_ex": 10 + 0 * t,
        "f_m": 1e4 * t,
        "mode": mode,
        "alarm": mode,
    }
    fig = plot_run(t, cols, "a title")
    labels = [a.get_ylabel() for a in fig.axes]
    assert "V_sens, stand-by (V)" in labels
    mode_ax = fig.axes[labels.index("mode")]
    assert [tl.get_text() for tl in mode_ax.get_yticklabels()] == ["stand-by", "activation", "restoration"]
    force_ax = fig.axes[labels.index("force (N)")]
    assert any("clipped at 50 N" in ln.get_label() for ln in force_ax.get_lines())
    assert layout_problems(fig) == []
    plt.close(fig)
