"""The progress bar draws on a terminal (forced here) and stays silent otherwise."""

import io

from cosim.progress import ProgressBar


def test_draws_when_forced_and_is_silent_on_a_pipe():
    s = io.StringIO()
    bar = ProgressBar("run x", stream=s, every=0.0, force=True)
    for f in (0.0, 0.5, 1.0):
        bar(f)
    bar.close()
    text = s.getvalue()
    assert "100.0%" in text and " 50.0%" in text and text.endswith("\n")
    quiet = io.StringIO()
    ProgressBar("run x", stream=quiet)(0.5)
    assert quiet.getvalue() == ""
