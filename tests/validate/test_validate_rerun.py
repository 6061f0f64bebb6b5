"""``selfsense validate --rerun``: the FEM separations computed again, one run per
variant; on Dask the same columns as in this process, and validated like the CSVs."""

import re
import time

import numpy as np

from cosim.validate import validate_variant
from cosim.validate_rerun import rerun_separations

#: coarse and short: the load at 5 ms, 3 ms of separation
COARSE = ["mesh.h_core=2e-3", "mesh.h_air=1.6e-2", "run.stop_time=0.008"]


def test_rerun_on_dask_equals_in_process():
    variants = ("laminated", "solid")
    events: list = []  # (time, estimate line or progress fraction), in the order they came
    stamp = lambda e: events.append((time.perf_counter(), e))  # noqa: E731
    a = rerun_separations(variants, COARSE, progress=stamp, log=stamp)
    end = time.perf_counter()
    b = rerun_separations(variants, COARSE, dask={"scheduler": None, "workers": 2}, log=stamp)
    # the estimate comes before the first run ends (the first progress), with the runs' size
    line = str(events[0][1])
    m = re.fullmatch(r"validate --rerun: 2 FEM runs, (\d+) steps; about ([\d.e+-]+) s of FEM \(.*\)", line)
    assert m and int(m.group(1)) == 2 * 40, events[0]
    assert [e for _, e in events[1:3]] == [0.5, 1.0]
    assert events[3][1].startswith("validate --rerun: 2 FEM runs, 80 steps on 2 workers; about ")
    # ... and within 3x of the wall time of the runs after it (in this process): the
    # estimate's step cost (1.4 solves a moving step) is a measured mean whose spread over
    # meshes and the 2-core machine's changing load is within 2x; a missing part (the
    # mesh and assembly of each run, a wrong step count) takes it out of 3x
    wall = end - events[0][0]
    assert wall / 3 <= float(m.group(2)) <= 3 * wall, (m.group(2), wall)
    for v in variants:
        assert a[v].keys() == b[v].keys()
        for k in a[v]:
            assert a[v][k].tobytes() == b[v][k].tobytes(), (v, k)
        assert a[v]["x"][-1] > 1e-4  # the armature left its 100 um spacer under 16 N
    # the eddy currents of the solid armature slow the separation (Figs 5.9-5.13)
    assert a["solid"]["x"][-1] < a["laminated"]["x"][-1]
    rows = validate_variant("laminated", ("table",), a["laminated"])
    assert {r.mode for r in rows} == {"replay", "coupled"}
    assert all(np.isfinite(r.metrics["V_rms_over_dip"]) for r in rows)
