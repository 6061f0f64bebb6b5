"""FEM against the lumped coils on held-out FEM runs (``selfsense validate``).

Profiles (:mod:`cosim.validate_profiles`): the shipped 16 N separation from a held 100 um
opening (``data/fem/separation_<variant>.csv``, Figs 5.9-5.13), the 16 N separations from
contact at Z_x = 1100 and 3000 ohm, the Table 5.3 60 N step, ``recovery.toml`` with the
95 V activation at 8, 12 and 16 ms and with the capacitor and the supplementary inductor
(flux, energy junction) at 12 ms, and a 30 N/ms ramp at the UL stand-by 50 mA (stored
under ``data/fem/validation``), all with linear materials. No fit saw them (the cells of
``data/calibration/fem_solid.toml`` were fitted on the held switch-on and the moving
training run ``data/fem/cases/training_motion.toml``, 45 N from 50 um). Lumped coils:
the analytic law with and without the cells, the table law
(``data/fem/tables_linear.csv``: the same linear materials as the FEM runs) with and
without them, and the baseline ``analytic+curve``: the thesis's own form 5.44, the
analytic law with the FEM run's own ``x_eddy(t)`` (its extraction 5.43) replayed
(``coil.eddy = "curve"``), which the calibrated cells must match or beat on V_sens; and
``table+curve``, the table law with the part of the FEM's ``x_eddy`` its static law does
not hold (:func:`table_curve`), the same comparison with the FEM's statics and force.
Modes: ``replay`` (the FEM's ``x(t)`` imposed, :func:`cosim.lumped.replay.replay`, with a
capacitor or inductor :func:`cosim.lumped.replay_activation.replay_activation`) and
``coupled`` (the monolithic reference with the same load, mass and activation).

Metrics (the required linear-regime bounds, :data:`BOUNDS`), over the window from the load
onset to 5 ms after the FEM's largest drop of ``V_sens`` (coupled runs of a profile that
starts open: up to the FEM's return to the start opening, where the lumped armature's
contact is): RMS ``V_sens`` error / the FEM dip, the dip, ``x`` error / the FEM's
``x_max`` (coupled), ``x_eddy`` error / the FEM curve's peak (both extracted by 5.43 from
``i``, ``psi`` and ``x``, so leakage counts in both), the 120 mV threshold alarm time
(one detector sample, 0.1 ms), the held verdict; reported besides (no bound): RMS errors
of ``psi``, ``i`` and ``x`` over their FEM ranges (NRMSE). The calibrated coil of a
variant is the table law with that variant's cells (laminated: none needed, sigma = 0;
solid: ``fem_solid.toml``; partial: ``fem_partial.toml``, from ``selfsense calibrate``);
only calibrated coils count for the exit code (not the baseline, which has seen the FEM
run it is compared with).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = [
    "BOUNDS",
    "GLR",
    "VARIANTS",
    "Row",
    "validate_variant",
    "validate_profile",
    "COILS",
    "BASELINE",
    "BASELINES",
    "table_curve",
    "glr_alarm",
    "is_calibrated",
    "window",
]

ROOT = Path(__file__).resolve().parents[1]
FEM_DIR = ROOT / "data" / "fem"
TABLE = FEM_DIR / "tables_linear.csv"
CELLS = {
    "solid": ROOT / "data" / "calibration" / "fem_solid.toml",
    "partial": ROOT / "data" / "calibration" / "fem_partial.toml",
    "laminated": None,
}
#: cells for the analytic law, which has no armature flux (``psi_a``) of its own: the
#: variant's cells fitted on the coil's flux, where shipped
CELLS_COIL_FLUX = {"solid": ROOT / "data" / "calibration" / "fem_solid_coilflux.toml"}
VARIANTS = ("laminated", "partial", "solid")
#: the thesis's 5.44 with the FEM run's own x_eddy(t): a baseline, never calibrated
BASELINE = "analytic+curve"
#: the baselines: 5.44 on the analytic law, and on the table law (:func:`table_curve`)
BASELINES = (BASELINE, "table+curve")
COILS = ("analytic", "analytic+cells", "table", "table+cells", *BASELINES)
#: metric -> bound (relative unless noted)
BOUNDS = {
    "V_rms_over_dip": 0.01,
    "dip_rel": 0.02,
    "x_over_xmax": 0.02,
    "x_eddy_over_peak": 0.05,
    "t_alarm_s": 1e-4,
    "t_glr_s": 1e-4,
}
#: GLR of Section 5.4 (Table 5.3: h = 50, M = 20; sigma assumed as the shipped scenarios'
#: noise_sigma, theta0 = V_sb), sampled every T_s (one "detector sample" of the bounds)
GLR = {"h": 50.0, "M": 20, "sigma": 0.005, "T_s": 1e-4}
THRESHOLD = 0.12  # V below V_sb (UL test)
X_FAIL = 5e-3  # m
I_NEVER = 100.0  # A: an i_safe the coil never reaches (the FEM keeps V_up to the end)
#: activations of the FEM's moving armature (no restoration)
ACTIVATIONS = ("direct", "capacitor", "inductor")


@dataclass
class Row:
    """One (profile, variant, coil, mode) comparison."""

    variant: str
    coil: str
    mode: str
    calibrated: bool
    metrics: dict
    curves: dict
    profile: str = "separation"

    def passed(self) -> bool:
        """All bounds of :data:`BOUNDS` met (NaN metrics, i.e. not applicable, pass)."""
        # 1e-9 relative slack: an alarm exactly one sample apart is within the bound
        return all(
            not (v > BOUNDS[k] * (1 + 1e-9)) for k, v in self.metrics.items() if k in BOUNDS
        ) and self.metrics.get("held_same", True)


def _coil(variant: str, name: str, x_s: float, case: dict, fem: dict | None = None, cells_file=None):
    """CoilParams of ``name`` for ``variant``; ``x_s`` the spacer opening (coupled mode);
    ``fem`` the FEM curves (the baseline replays their ``x_eddy``); ``cells_file`` a
    calibration file in place of the variant's shipped one (the table coils')."""
    from .calibration import load_cell_flux, load_eddy
    from .lumped.coil import CoilParams
    from .lumped.coil_table import load_table_law
    from .lumped.eddy_cells import NO_EDDY
    from .lumped.eddy_curve import EddyCurve

    c = case["coil"]
    if name in BASELINES:
        assert fem is not None  # a baseline replays the FEM run's own x_eddy(t)
        law = load_table_law(TABLE) if name == "table+curve" else None
        xe = table_curve(fem, c, law) if law is not None else np.asarray(fem["x_eddy"], float)
        curve = EddyCurve(np.asarray(fem["time"], float), xe)
        law = law.shifted(x_s) if law is not None and x_s > 0 else law
        return CoilParams(c["N"], c["A_eq"], c["l"], c["x0"] + x_s, c["R_c"], c["m"], NO_EDDY, law, curve)
    cells = name.endswith("+cells")
    path = (
        (cells_file or CELLS.get(variant))
        if name.startswith("table")
        else CELLS_COIL_FLUX.get(variant, CELLS.get(variant))
    )
    if cells and variant != "laminated" and path is None:
        return None  # no cells shipped for this variant
    eddy = load_eddy(path) if cells and path is not None else NO_EDDY
    # cells fitted on the armature's flux (the calibration's [eddy] cell_flux) need the table
    flux = load_cell_flux(path) if cells and path is not None else "coil"
    law = None
    if name.startswith("table"):
        law = load_table_law(TABLE)
        law = law.shifted(x_s) if x_s > 0 else law
    elif flux == "armature":
        return None  # the analytic law has no armature flux of its own
    m = c["m"]
    return CoilParams(c["N"], c["A_eq"], c["l"], c["x0"] + x_s, c["R_c"], m, eddy, law, cell_flux=flux)


def table_curve(fem: dict, coil: dict, law) -> np.ndarray:
    """The part of the FEM's eddy-displacement a table law does not hold, m.

    5.43 measures ``x_eddy`` against the analytic law, so it holds the FEM's leakage and
    fringing, which the table's ``psi(x, i)`` holds already. Both are reluctances in
    series, ``R = (l + x0 + x + x_eddy)/(mu0 A_eq)`` with ``R = N^2 i / psi``; the table's
    own (static) one at the FEM's ``(x, i)`` is taken off:
    ``x_eddy - x_table = mu0 A_eq N^2 i (1/psi_FEM - 1/psi_table(x, i))``. With a linear
    table (``psi`` proportional to ``i``) the table law plus this curve carries the FEM's
    ``psi`` at the FEM's ``(x, i)`` exactly.

    Parameters
    ----------
    fem : dict
        FEM curves: ``i`` (A), ``psi`` (Wb), ``x`` (m, the opening from contact).
    coil : dict
        The case's ``[coil]`` (``N``, ``A_eq``).
    law : TableLaw
        The static table law (unshifted: openings from contact).
    """
    from .lumped.constants import MU0

    i, psi, x = (np.asarray(fem[k], float) for k in ("i", "psi", "x"))
    psi_t = np.array([law.psi(float(a), float(b)) for a, b in zip(x, i)])
    k = MU0 * coil["A_eq"] * coil["N"] ** 2
    ok = (psi != 0) & (psi_t != 0)
    return np.where(ok, k * i * (1 / np.where(ok, psi, 1) - 1 / np.where(ok, psi_t, 1)), 0.0)


def _circuit(case: dict) -> dict:
    """Scenario ``[circuit]`` of a FEM case: stand-by, and the FEM's activation (direct,
    capacitor or inductor) at ``solver.t_activate`` (``t_trigger``) kept to the end
    (``i_safe`` never reached)."""
    ci, t_act = case["circuit"], case["solver"]["t_activate"]
    out = {"V_sup": ci["V_sup"], "Z_x": ci["Z_x"], "activation": "none"}
    if ci["activation"] in ACTIVATIONS and t_act >= 0:
        out.update(activation=ci["activation"], V_up=ci["V_up"], R_on=ci["R_on"])
        out.update(t_trigger=t_act, i_safe=I_NEVER)
        if ci["activation"] != "direct":  # the capacitor's or the inductor's keys
            out.update({k: ci[k] for k in ("C", "V_C0", "L_s", "i_2", "R_s", "junction")})
    return out


def _coupled(coil, case: dict, t) -> dict:
    from dataclasses import replace

    from .lock_params import lock_params
    from .lumped.reference import simulate
    from .thesis_data import scenario

    ld = case["load"]
    load = {k: ld[k] for k in ("kind", "F", "t_start")}
    if ld["kind"] == "table":
        load["file"] = str(ld["file"])
    sc = scenario(
        "validate",
        coil={k: case["coil"][k] for k in ("N", "A_eq", "l", "R_c", "m")},
        run={"stop_time": float(t[-1]), "output_interval": float(t[1] - t[0])},
        circuit=_circuit(case),
        load=load,
    )
    res = simulate(replace(lock_params(sc), coil=coil))
    return {k: np.interp(t, res.time, res.columns[k]) for k in ("i", "V_sens", "psi", "x", "x_eddy", "f_m")}


def _alarm(t, V, V_sb) -> float:
    below = np.nonzero(V_sb - V >= THRESHOLD)[0]
    if below.size == 0:
        return math.nan
    j = below[0]
    if j == 0:
        return float(t[0])
    d0, d1 = V_sb - V[j - 1] - THRESHOLD, V_sb - V[j] - THRESHOLD
    return float(t[j - 1] + (t[j] - t[j - 1]) * (-d0) / (d1 - d0))


def glr_alarm(t, V, t0: float) -> float:
    """First GLR alarm time (s) of the noise-free ``V_sens(t)`` sampled every ``GLR["T_s"]``
    from ``t0`` (linear between the given samples), ``theta0 = V(t_0)``; NaN if none.

    Parameters
    ----------
    t, V : ndarray
        Times (s) and V_sens (V).
    t0 : float
        Load onset, s (sampling starts there).
    """
    from .lumped.detector import glr_statistic

    ts = np.arange(t0, t[-1] + 1e-12, GLR["T_s"])
    ys = np.interp(ts, t, V)
    M = int(GLR["M"])
    for k in range(ts.size):
        if glr_statistic(ys[max(0, k - M + 1) : k + 1], float(V[0]), GLR["sigma"]) >= GLR["h"]:
            return float(ts[k])
    return math.nan


def _dt(a: float, b: float) -> float:
    """|a - b|; 0 when both are NaN (no alarm), inf when only one is."""
    if math.isfinite(a) and math.isfinite(b):
        return abs(a - b)
    return 0.0 if math.isfinite(a) == math.isfinite(b) else math.inf


def _x_eddy(lum: dict, x, coil: dict) -> np.ndarray:
    """The thesis's extraction (5.43, :func:`fem.extraction.eddy_quantities`) applied to the
    lumped run, as to the FEM's: eddy currents and leakage/fringing lumped together."""
    from fem.extraction import eddy_quantities

    return eddy_quantities(
        lum["i"], lum["psi"] / coil["N"], x, coil["N"], coil["A_eq"], coil["l"], coil["x0"]
    )["x_eddy"]


def _nrmse(a, b) -> float:
    """RMS of ``a - b`` over the range of ``b`` (NaN for a constant ``b``)."""
    span = float(np.ptp(b))
    return float(np.sqrt(np.mean((a - b) ** 2)) / span) if span > 0 else math.nan


def window(t, fem: dict, t0: float, x_s: float, coupled: bool, t_act: float = -1.0) -> tuple:
    """The metrics' windows ``(w, w_V)`` (boolean masks over ``t``): from the load onset
    ``t0`` to 5 ms after the FEM's largest drop of ``V_sens``, or with an activation at
    ``t_act >= 0`` to the end; coupled runs that start open (``x_s > 0``) end at the
    FEM's last row above ``x_s`` before its return (the lumped armature's contact).
    ``w_V``, the window of the ``V_sens`` metrics, ends before the activation (after it ``V_sens`` is the
    source's ``V_up - R_on i``, no sensing signal).

    Parameters
    ----------
    t : ndarray
        Sample times, s.
    fem : dict
        FEM curves (``V_sens`` in V, ``x`` in m).
    t0 : float
        Load onset, s.
    x_s : float
        Opening at the start, m.
    coupled : bool
        Coupled mode.
    t_act : float
        Activation time, s (negative: none).
    """
    t1 = t[int(np.argmin(fem["V_sens"]))] + 5e-3 if t_act < 0 else float(t[-1])
    if coupled and x_s > 0:
        x = fem["x"]
        j = int(np.argmax(x))
        back = np.nonzero((t > t[j]) & (x <= x_s))[0]
        if back.size:
            # the last row above x_s: on the next one the FEM armature is already
            # below it, where the lumped one sits on its contact at x_s
            t1 = min(t1, float(t[back[0] - 1]))
    w = (t >= t0) & (t <= t1)
    return w, (w & (t < t_act - 1e-9)) if t_act >= 0 else w


def _metrics(t, fem: dict, lum: dict, ws, coupled: bool) -> dict:
    w, wV = ws
    Vf, Vl = fem["V_sens"], lum["V_sens"]
    V_sb = Vf[0]
    pre = wV | (t < t[wV][0])  # the dip before any activation
    dip_f, dip_l = V_sb - Vf[pre].min(), Vl[0] - Vl[pre].min()
    m = {
        "dip_fem_V": dip_f,
        "dip_lumped_V": dip_l,
        "V_rms_over_dip": float(np.sqrt(np.mean((Vl[wV] - Vf[wV]) ** 2)) / dip_f),
        "dip_rel": abs(dip_l / dip_f - 1),
        "psi_nrmse": _nrmse(lum["psi"][w], fem["psi"][w]),
        "i_nrmse": _nrmse(lum["i"][w], fem["i"][w]),
    }
    xe = np.abs(fem["x_eddy"][w]).max()
    m["x_eddy_over_peak"] = (
        float(np.abs(lum["x_eddy"][w] - fem["x_eddy"][w]).max() / xe) if xe > 0 else math.nan
    )
    ta_f, ta_l = _alarm(t, Vf, V_sb), _alarm(t, Vl, Vl[0])
    m["t_alarm_fem_s"], m["t_alarm_lumped_s"] = ta_f, ta_l
    m["t_alarm_s"] = _dt(ta_l, ta_f)
    tg_f, tg_l = glr_alarm(t, Vf, t[w][0]), glr_alarm(t, Vl, t[w][0])
    m["t_glr_fem_s"], m["t_glr_lumped_s"] = tg_f, tg_l
    m["t_glr_s"] = _dt(tg_l, tg_f)
    if coupled:
        xm = fem["x"].max()
        m["x_over_xmax"] = float(np.abs(lum["x"][w] - fem["x"][w]).max() / xm)
        m["x_nrmse"] = _nrmse(lum["x"][w], fem["x"][w])
        m["held_same"] = bool((fem["x"].max() < X_FAIL) == (lum["x"].max() < X_FAIL))
    else:
        m["x_over_xmax"] = m["x_nrmse"] = math.nan
    return m


def _replay(coil, t, x, v, case: dict, t_act: float, drive) -> dict:
    """The replay of the FEM's ``x(t)`` (and its velocity ``v``): the Thevenin drive
    (stand-by, a direct activation), or the capacitor or inductor circuit from the
    FEM's activation time."""
    from .lumped.replay import replay

    if t_act >= 0 and case["circuit"]["activation"] in ("capacitor", "inductor"):
        from .lumped.replay_activation import replay_activation

        h = float(case["solver"]["step"])
        t_grid = math.ceil(t_act / h - 1e-12) * h  # the FEM's first grid time >= t_act
        return replay_activation(coil, t, x, case["circuit"], t_grid, v=v)
    V_th, R_th = drive
    return replay(coil, t, x, V_th, R_th, breaks=(t_act,) if t_act >= 0 else ())


def is_calibrated(variant: str, coil: str) -> bool:
    """The variant's calibrated coil: the table law with its cells (laminated: none).

    Parameters
    ----------
    variant : str
        Armature variant.
    coil : str
        One of :data:`COILS`.
    """
    return variant in CELLS and coil == ("table" if variant == "laminated" else "table+cells")


def validate_profile(
    profile: str,
    variant: str,
    coils=COILS,
    modes=("replay", "coupled"),
    fem: dict | None = None,
    cells=None,
) -> list[Row]:
    """Every (coil, mode) comparison of one armature variant on one held-out profile.

    Parameters
    ----------
    profile : str
        A name of :data:`cosim.validate_profiles.PROFILES`.
    variant : str
        Armature variant (one of the profile's).
    coils : sequence of str
        Lumped coils of :data:`COILS`.
    modes : sequence of str
        ``replay`` and/or ``coupled``.
    fem : dict, optional
        The FEM columns (``time`` and the ``results.csv`` columns, SI) to compare with,
        e.g. from :mod:`cosim.validate_rerun`; default the profile's stored CSV.
    cells : path, optional
        A calibration file for the table coils' cells in place of the variant's shipped
        one (:data:`CELLS`), e.g. a refit of ``selfsense calibrate``.
    """
    from .fem_case import drive
    from .results import read_results
    from .validate_profiles import PROFILES, load_profile_case, stored_path

    prof = PROFILES[profile]
    case = load_profile_case(prof, variant)
    fem = read_results(stored_path(prof, variant)) if fem is None else fem
    t = fem["time"]
    x_s = float(case["geometry"]["x"])
    t0 = float(case["solver"]["hold_until"]) or float(case["load"]["t_start"])
    V_th, R_th = drive(case)
    t_act = float(case["solver"]["t_activate"])
    if not (t_act >= 0 and case["circuit"]["activation"] in ACTIVATIONS):
        t_act = -1.0
    # the inductor junction jumps i and psi at t_act: the FEM's row there is the state
    # before it (the next step applies the junction), the coupled reference's the state
    # after it (its recorder fills that row once the activation is applied), so that one
    # row compares the two sides of the jump; it is left out of the metrics in both modes
    # (docs/validation.md, "Capacitor and inductor recoveries")
    jump = t_act >= 0 and case["circuit"]["activation"] == "inductor"
    rows = []
    for name in coils:
        c_rep = _coil(variant, name, 0.0, case, fem, cells)
        if c_rep is None:
            continue
        cal = is_calibrated(variant, name)
        for mode in modes:
            if mode == "replay":
                lum = _replay(c_rep, t, fem["x"], fem.get("v"), case, t_act, (V_th, R_th))
            else:
                lum = _coupled(_coil(variant, name, x_s, case, fem, cells), case, t)
                lum["x"] = lum["x"] + x_s
            coupled = mode == "coupled"
            lum["x_eddy"] = _x_eddy(lum, lum["x"] if coupled else fem["x"], case["coil"])
            w = window(t, fem, t0, x_s, coupled, t_act)
            if jump:
                w = (w[0] & ~np.isclose(t, t_act, rtol=0.0, atol=1e-9), w[1])
            cur = {"t": t, "fem": fem, "lumped": lum}
            rows.append(Row(variant, name, mode, cal, _metrics(t, fem, lum, w, coupled), cur, profile))
    return rows


def validate_variant(variant: str, coils=COILS, fem: dict | None = None) -> list[Row]:
    """Every (coil, mode) comparison of one armature variant on the 16 N separation.

    Parameters
    ----------
    variant : str
        Armature variant.
    coils : sequence of str
        Lumped coils of :data:`COILS`.
    fem : dict, optional
        The FEM columns to compare with (default the shipped CSV).
    """
    return validate_profile("separation", variant, coils, fem=fem)
