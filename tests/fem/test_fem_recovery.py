"""The curated recovery case (data/fem/cases/recovery.toml): stand-by, 16 N separation,
95 V activation at 12 ms, the armature back in contact; the energy balances."""

import json
from pathlib import Path

import numpy as np

from cosim.results import read_results

CASE = Path(__file__).resolve().parents[2] / "data" / "fem" / "cases" / "recovery.toml"


def test_recovery_case_returns_to_contact(cli, tmp_path):
    code, _, err = cli("fem", "run", CASE, "--out", tmp_path)
    assert code == 0, err
    r = read_results(tmp_path / "results.csv")
    t, x, i = r["time"], r["x"], r["i"]
    # measured: x_max 0.22 mm at 15 ms, 103 mA at 15 ms, contact again at 18.4 ms
    assert 1.5e-4 < x.max() < 3e-4 and 0.013 < t[np.argmax(x)] < 0.017
    assert np.interp(0.015, t, i) > 4 * i[0]
    back = t[(t > 0.012) & (x == 0.0)]
    assert back.size and back[0] < 0.022 and np.all(x[t >= back[0]] == 0.0)
    s = json.loads((tmp_path / "summary.json").read_text())
    # Euler and BDF2 at Z_x, and at R_on (the step of the activation is implicit Euler)
    assert s["energy_balance_ok"] and s["factorizations"] == 4
