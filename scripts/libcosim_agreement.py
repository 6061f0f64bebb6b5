"""Print, per shipped scenario, the largest deviation of libcosim (its SSP loader on the
exported file) from our Jacobi master, relative to each signal's largest magnitude, over
the samples tests/cosim/test_libcosim.py compares (it asserts 1e-9).

    python scripts/libcosim_agreement.py [FMU_FOLDER]     # default: the per-user cache
"""

import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "cosim"))

import test_libcosim as T  # noqa: E402  (the test's sampling, masks and libcosim runner)

from cosim.master import cosimulate, fmu_paths, grid  # noqa: E402
from cosim.scenario import load_scenario  # noqa: E402
from cosim.ssp import export_ssp  # noqa: E402
from fmus.build import cached_fmus  # noqa: E402


def main(folder=None):
    fmus = fmu_paths(folder) if folder else cached_fmus()
    for name in T.SCENARIOS:
        sc = load_scenario(T.DATA / "scenarios" / f"{name}.toml", ["cosim.coupling=jacobi"])
        H, n, every = grid(sc)
        with tempfile.TemporaryDirectory() as d:
            ssp = export_ssp(sc, fmus, Path(d) / "lock.ssp")
            ref = cosimulate(sc, fmus, compat="libcosim").columns
            types = T._types(fmus)
            lc = T.run_ssp(ssp, H, n, types)
        masks = T._masks(sc, fmus, ref)
        worst, where = 0.0, None
        for k in types:
            got, want, keep = lc[k][every - 1 :: every], ref[k][1:], ~masks[k][1:]
            if keep.any():
                e = np.max(np.abs(got[keep] - want[keep])) / max(np.max(np.abs(want)), 1e-300)
                if e > worst:
                    worst, where = e, k
        print(f"{name:22s} largest relative deviation {worst:.2e} ({where})")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
