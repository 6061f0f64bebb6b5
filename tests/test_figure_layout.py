"""The figures' layout check catches labels hidden behind the next panel."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from cosim.gallery.figure import FigureData, Curve, Panel, layout_problems, render_figure  # noqa: E402


def test_stacked_panels_without_layout_overlap_and_ours_do_not():
    fig, ax = plt.subplots(3, 1, figsize=(7, 8.4))       # the former layout: no layout engine
    for a in ax:
        a.plot([0, 1], [0, 1])
        a.set_xlabel("time (s)")
    assert any("time (s)" in p for p in layout_problems(fig))
    plt.close(fig)
    data = FigureData("9.9", "t", "time", "time (s)", [Curve("a", [0, 1], {"y": [0, 1], "z": [1, 0]})],
                      [Panel("y", "y (V)"), Panel("z", "z (A)"), Panel("y", "y again (V)")])
    fig = render_figure(data)
    assert layout_problems(fig) == []
    plt.close(fig)
