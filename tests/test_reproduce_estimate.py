"""``selfsense reproduce`` prints an estimate of its time before the first figure: the
stored wall time of each figure (``data/figures/wall_times.json``) x this machine's speed
now against the stored run's (:mod:`cosim.figure_times`)."""

import io
import json
import re
import time
from contextlib import redirect_stderr, redirect_stdout

import pytest

from cosim import figure_times, figures
from cosim.cli import main


class _Stamped(io.StringIO):
    """A text stream that keeps the time of each write."""

    def __init__(self):
        super().__init__()
        self.stamps: list[tuple[float, str]] = []

    def write(self, s):
        self.stamps.append((time.perf_counter(), s))
        return super().write(s)


def test_estimate_before_the_first_figure_and_within_3x_of_the_wall_time(tmp_path):
    buf = _Stamped()  # stdout and stderr in one stream, so that their order shows
    with redirect_stdout(buf), redirect_stderr(buf):
        code = main(["reproduce", "5.4", "--fast", "--out", str(tmp_path)])
    end = time.perf_counter()
    text = buf.getvalue()
    assert code == 0, text
    m = re.search(r"reproduce: 1 figure \(fast\); about ([\d.e+-]+) s \(.*probe (\d+) ms\)", text)
    assert m, text
    assert text.index(m.group(0)) < text.index("Fig. 5.4:")
    # within 3x of the wall time after it: the stored times are one run's on the same
    # loaded 2-core machine and the probe corrects for its speed then and now; what it
    # cannot see (load changing during the run, a figure's share of what an earlier one
    # computed) stayed within 2x in our runs; a figure left out or the other mode's
    # times (2-6x longer) takes it out of 3x
    wall = end - next(t for t, s in buf.stamps if s.startswith("reproduce:"))
    assert wall / 3 <= float(m.group(1)) <= 3 * wall, (m.group(1), wall)
    # the run's own times, for figure_times.store
    run = json.loads((tmp_path / "wall_times.json").read_text())
    assert run["mode"] == "fast" and list(run["figures"]) == ["5.4"]
    assert 0 < sum(run["figures"].values()) <= wall


def test_every_figure_has_a_stored_time_in_both_modes():
    # `reproduce all`'s estimate counts a figure without one at the median; a new figure
    # needs `selfsense reproduce all [--fast]` and `python -m cosim.figure_times OUT`
    doc = json.loads(figure_times.STORED.read_text())
    for mode in ("fast", "full"):
        assert set(doc[mode]["figures"]) == set(figures.available()), mode
        assert doc[mode]["probe_s"] > 0


def test_estimate_scales_with_the_probe_and_counts_missing_figures():
    doc = json.loads(figure_times.STORED.read_text())["fast"]
    some = ["5.4", "6.3"]
    s, missing = figure_times.estimate(some, fast=True, probe=2 * doc["probe_s"])
    assert missing == 0 and s == pytest.approx(2 * sum(doc["figures"][f] for f in some))
    s2, missing = figure_times.estimate([*some, "no-such"], fast=True, probe=doc["probe_s"])
    assert missing == 1 and s2 > s / 2


def test_store_joins_runs_at_the_first_runs_speed(tmp_path):
    # two runs of one mode, the second on a machine twice as slow: its times are halved
    for name, probe, figs in (("a", 0.1, {"5.4": 1.0}), ("b", 0.2, {"5.5": 4.0})):
        (tmp_path / name).mkdir()
        body = {"mode": "full", "probe_s": probe, "figures": figs, "command": f"run {name}"}
        (tmp_path / name / "wall_times.json").write_text(json.dumps(body))
    table = tmp_path / "stored.json"
    figure_times.store([tmp_path / "a", tmp_path / "b"], table)
    doc = json.loads(table.read_text())["full"]
    assert doc["probe_s"] == 0.1 and doc["figures"] == {"5.4": 1.0, "5.5": 2.0}
    s, missing = figure_times.estimate(["5.4", "5.5"], fast=False, probe=0.3, path=table)
    assert missing == 0 and s == pytest.approx(9.0)
