"""The energy report of a run: stand-by against nominal power, the saving, and the energy
of one activation (summary.json ``energy`` and the screen).

Stand-by through ``Z_x`` draws ``V_sup i_sb`` from the supply, the nominal lock
``V_sup i_n`` with ``i_n = V_sup / R_c``: the power saving equals the current saving
``1 - i_sb / i_n`` (the thesis's "more than 75 %", Section 6.4). A regulated stand-by
supply that delivers only what the coil dissipates, ``R_c i_sb^2`` (an ideal converter),
saves ``1 - (i_sb / i_n)^2``. The activation energy is what the supplies deliver from
activation to restoration (to the end of the run if restoration never comes).
"""

from __future__ import annotations

import numpy as np

from .params import CircuitParams

__all__ = ["THESIS_SAVING_PCT", "energy_report", "format_energy"]

THESIS_SAVING_PCT = 75.0  # Section 6.4: "more than 75 % of the energy consumption"


def energy_report(
    circuit: CircuitParams, R_c: float, time, E_supply, t_activate, t_safe, P_supply=None
) -> dict:
    """Energy figures of a run (SI units; percentages in %).

    Parameters
    ----------
    circuit : CircuitParams
        The circuit (its ``V_sup`` and ``Z_x`` are read).
    R_c : float
        Coil resistance, ohm.
    time, E_supply : array_like
        Time (s) and supply energy since the start (J) of the run.
    t_activate, t_safe : float or None
        Start of activation and of restoration, s.
    P_supply : array_like, optional
        Supply power (W); its first value is reported as the measured stand-by power.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> circuit = SimpleNamespace(V_sup=12.2, Z_x=189.5)   # the fields read
    >>> r = energy_report(circuit, 54.5, [0.0, 1.0], [0.0, 0.61], None, None)
    >>> round(r["saving_current_ratio_pct"], 1), round(r["saving_regulated_pct"], 1)
    (77.7, 95.0)
    """
    V, Zx, Rc = circuit.V_sup, circuit.Z_x, R_c
    i_sb, i_n = V / (Rc + Zx), V / Rc
    P_sb, P_n, P_reg = V * i_sb, V * i_n, Rc * i_sb**2
    out = {
        "i_standby": i_sb,
        "i_nominal": i_n,
        "P_standby_Zx": P_sb,
        "P_standby_regulated": P_reg,
        "P_nominal": P_n,
        "saving_thesis_quote_pct": THESIS_SAVING_PCT,
        "saving_current_ratio_pct": 100.0 * (1.0 - i_sb / i_n),
        "saving_power_Zx_pct": 100.0 * (1.0 - P_sb / P_n),
        "saving_regulated_pct": 100.0 * (1.0 - P_reg / P_n),
        "E_activation": None,
        "t_activation": None,
        "standby_equivalent_s": None,
    }
    if P_supply is not None and len(P_supply):
        out["P_standby_measured"] = float(np.asarray(P_supply)[0])
    time, E = np.asarray(time, dtype=float), np.asarray(E_supply, dtype=float)
    if t_activate is not None and time.size:
        t_end = t_safe if t_safe is not None else float(time[-1])
        e = float(np.interp(t_end, time, E) - np.interp(t_activate, time, E))
        out.update(E_activation=e, t_activation=t_end - t_activate, standby_equivalent_s=e / P_sb)
    return out


def format_energy(r: dict) -> str:
    """The report as a few lines of text.

    Parameters
    ----------
    r : dict
        The report of :func:`energy_report`.
    """
    lines = [
        f"  stand-by current    {r['i_standby'] * 1e3:8.2f} mA   nominal {r['i_nominal'] * 1e3:.1f} mA",
        f"  supply power        stand-by via Z_x {r['P_standby_Zx']:.3f} W, "
        f"regulated {r['P_standby_regulated']:.3f} W,"
        f" nominal {r['P_nominal']:.3f} W",
        f"  saving              {r['saving_current_ratio_pct']:.1f} % from the current ratio "
        f"(thesis: more than {r['saving_thesis_quote_pct']:.0f} %), "
        f"power via Z_x {r['saving_power_Zx_pct']:.1f} %,"
        f" regulated stand-by supply {r['saving_regulated_pct']:.1f} %",
    ]
    if r["E_activation"] is not None:
        lines.append(
            f"  one activation      {r['E_activation']:.3f} J over {r['t_activation'] * 1e3:.1f} ms"
            f" (= {r['standby_equivalent_s']:.1f} s of stand-by through Z_x)"
        )
    return "\n".join(lines)
