"""The sign of S in h (2.10)/(A.3): dW/dt along the chapter-2 Jacobian transpose reaches
(k = 10 N/m, towards P1 and P2, damping sets one and two) against the right side of (A.5)
with the corrected and the printed h, and the fraction of samples where (2.8) holds.

Run: ``PYTHONPATH=. python benchmarks/arm_stability_sign.py``. dW/dt is a central
difference of W (A.4) along the closed loop's vector field (error ~1e-12 relative);
"miss" is the largest difference over the largest |dW/dt|.
"""

from __future__ import annotations

import numpy as np

from arm.metrics import lyapunov_w, stability_conditions
from cosim.arm_case import DATA, build, load_case
from cosim.gallery.arm import shipped_run, table_ref


def main() -> None:
    print(
        f"{'target':6s} {'damping':10s} {'miss corrected':>15s} {'miss printed':>13s} "
        f"{'(2.8) corrected':>16s} {'(2.8) printed':>14s}"
    )
    for point in ("P_1", "P_2"):
        for c_set in ("c_set_one", "c_set_two"):
            ov = (
                f"target.x_d={table_ref('table_2_1', point)}",
                f"controller.C={table_ref('table_2_2', c_set)}",
                "controller.kind=jt",
                "controller.k=10",
            )
            arm, traj, _ = shipped_run("ch2_reach", ov)
            case = load_case(DATA / "arm" / "ch2_reach.toml", list(ov))
            _, ctrl, _, x_d, _ = build(case)
            C, eps = case["controller"]["C"], 1e-6
            rate = []
            for q, qd in zip(traj.q, traj.qd):
                qdd = arm.acceleration(q, qd, ctrl.torque(0.0, q, qd, None))
                rate.append(
                    (
                        lyapunov_w(arm, q + eps * qd, qd + eps * qdd, 10.0, C, x_d)
                        - lyapunov_w(arm, q - eps * qd, qd - eps * qdd, 10.0, C, x_d)
                    )
                    / (2 * eps)
                )
            rate = np.array(rate)
            row = []
            for form in ("corrected", "printed"):
                st = stability_conditions(arm, traj, 10.0, C, x_d, 0.5, form)
                row.append((np.abs(st["w_rate"] - rate).max() / np.abs(rate).max(), st["holds_2_8"]))
            print(
                f"{point:6s} {c_set:10s} {row[0][0]:15.3g} {row[1][0]:13.3g} "
                f"{100 * row[0][1]:15.2f}% {100 * row[1][1]:13.2f}%"
            )


if __name__ == "__main__":
    main()
