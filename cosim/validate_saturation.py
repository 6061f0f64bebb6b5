"""The saturated regime of the table coil: the 95 V activation with B-H materials.

During the 95 V activation the armature skin saturates, and eddy cells fitted with the
linear materials (the 12 V switch-on and separation, B < 0.4 T,
``data/calibration/fem_solid_coilflux.toml``; the linear-regime set on the armature's
flux, ``fem_solid.toml``) are wrong there. This module holds the saturated-regime cell
set: Foster cells fitted (:func:`cosim.lumped.fit.fit_cells` with ``i_static``) on top of
the B-H static table (``data/fem/tables_bh.csv``) to a training FEM run, the activation
from the 21.6 mA stand-by with the armature held at contact
(``data/fem/cases/activation_bh.toml``), written as ``data/calibration/fem_solid_bh.toml``
(the cells on the coil's flux or, ``cell_flux = "armature"``, on the armature's, leakage
apart); and its validation on a held-out FEM run, the same activation from the UL
stand-by 50 mA (12.2 V through 189.5 ohm).

The moving B-H FEM is compared too (:func:`validate_recovery`): the recovery of
``recovery.toml`` (16 N from a held 100 um opening, 95 V through R_on = 0 at 12 ms) with
the B-H core and armature (``data/fem/cases/recovery_bh.toml``, run by
:func:`fem.dynamics_bh.run_moving_bh`), for the solid and the laminated armature
(:data:`RECOVERY_COILS`), in replay (the FEM's ``x(t)`` imposed) and coupled (the
monolithic reference with the same load, mass and activation) mode, stored as
``data/fem/validation/recovery_bh_12ms_<armature>.csv``. Its metrics are the same two,
from the activation on (coupled: up to the FEM's return to the start opening, where the
lumped armature's contact is, as :func:`cosim.validate.window`), plus ``x`` error over
the FEM's ``x_max`` and the held verdict (coupled).

Metrics, from the activation on: current RMS error over its range, and the time from the
activation to ``f_m = F_ex`` relative to the FEM's (the required bounds: 5 % each,
:data:`BOUNDS`), with ``F_ex`` twice the FEM's stand-by holding force of the run (506 N
from 21.6 mA, 3865 N from 50 mA: with the B-H materials' initial permeabilities the
stand-by force at 50 mA, 1932 N, is already above the 1400 N of Section 6.3.2); the time
to 1400 N is reported besides where the run starts below it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = [
    "BOUNDS",
    "F_EX",
    "RUNS",
    "RECOVERY",
    "RECOVERY_COILS",
    "SatRow",
    "fem_activation",
    "fem_recovery",
    "fit_saturated",
    "recovery_stored",
    "validate_recovery",
    "validate_saturation",
    "write_saturated",
    "write_tables",
]

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "data" / "fem" / "cases" / "activation_bh.toml"
RECOVERY_CASE = ROOT / "data" / "fem" / "cases" / "recovery_bh.toml"
STORE = ROOT / "data" / "fem" / "validation"
TABLE_BH = ROOT / "data" / "fem" / "tables_bh.csv"
TABLE_LIN = ROOT / "data" / "fem" / "tables_linear.csv"
#: the 12 V switch-on and separation cells of the solid armature (on the coil's flux)
CELLS_12V = ROOT / "data" / "calibration" / "fem_solid_coilflux.toml"
CELLS_BH = ROOT / "data" / "calibration" / "fem_solid_bh.toml"
#: the linear-regime cells of the solid armature (on the armature's flux)
CELLS_LIN = ROOT / "data" / "calibration" / "fem_solid.toml"
F_EX = 1400.0  # N, Section 6.3.2 (reported besides)
BOUNDS = {"i_nrmse": 0.05, "t_force_rel": 0.05}
#: run name -> overrides of activation_bh.toml (training first)
RUNS = {
    "activation_bh_21mA": (),
    "activation_bh_50mA": ("circuit.V_sup=12.2", "circuit.Z_x=189.5"),
}
TRAIN, HELD_OUT = "activation_bh_21mA", "activation_bh_50mA"
#: lumped coils compared: name -> (table, cells)
COILS = {
    "table_bh+cells_bh": (TABLE_BH, CELLS_BH),
    "table_bh+cells_12V": (TABLE_BH, CELLS_12V),
    "table_bh+cells_lin": (TABLE_BH, CELLS_LIN),
    "table_linear+cells_12V": (TABLE_LIN, CELLS_12V),
    "analytic+cells_12V": (None, CELLS_12V),
}
#: the moving B-H recovery (run name of :func:`recovery_stored`)
RECOVERY = "recovery_bh_12ms"
#: armature -> lumped coils compared on the recovery, name -> (table, cells); the first
#: is the armature's calibrated coil (laminated: no cells, sigma = 0)
RECOVERY_COILS = {
    "solid": {
        "table_bh+cells_bh": (TABLE_BH, CELLS_BH),
        "table_bh+cells_12V": (TABLE_BH, CELLS_12V),
        "table_bh+cells_lin": (TABLE_BH, CELLS_LIN),
        "table_bh": (TABLE_BH, None),
        "table_linear+cells_12V": (TABLE_LIN, CELLS_12V),
    },
    "laminated": {"table_bh": (TABLE_BH, None), "table_linear": (TABLE_LIN, None)},
}
#: FEM columns stored for the recovery (results.csv of ``fem run``, SI)
RECOVERY_COLUMNS = ("i", "V_sens", "psi", "x", "v", "f_m", "F_ex", "x_eddy")
#: metric keys of every row (NaN where not applicable)
METRICS = (
    "i_nrmse",
    "i_max_over_range",
    "t_force_fem_s",
    "t_force_lumped_s",
    "t_force_rel",
    "F_ex_N",
    "t_1400N_rel",
    "psi0_rel",
    "x_over_xmax",
    "held_same",
)


def _case(run: str) -> dict:
    from .fem_case import load_case

    return load_case(CASE, list(RUNS[run]))


def stored(run: str) -> Path:
    """Stored FEM curve of ``run`` (solid armature)."""
    return STORE / f"{run}_solid.csv"


def fem_activation(run: str, write: bool = False) -> dict:
    """Run the FEM of ``run`` (48 s on the loaded 2-core machine: Newton per step); with
    ``write`` also store it (:func:`stored`).

    Parameters
    ----------
    run : str
        A key of :data:`RUNS`.
    write : bool
        Rewrite the stored curve.
    """
    return _fem_curves(_case(run), ("i", "V_sens", "psi", "x", "f_m"), stored(run) if write else None)


def _fem_curves(case: dict, columns, path: Path | None, metadata: bool = True) -> dict:
    """Run the FEM of ``case``; ``{"time": ..., column: ...}`` (SI) of ``columns``,
    also written to ``path`` when given (``metadata``: the results file's header)."""
    from .results import write_results
    from .validate_profiles import case_curves

    got = case_curves(case, columns)
    if path is not None:
        write_results(path, got["time"], {k: got[k] for k in columns}, metadata=metadata)
    return got


def _coil(table, cells, x_s: float = 0.0):
    """CoilParams of the case's coil with ``table`` (None: the analytic law) and the cells
    of the calibration file ``cells`` (None: none); ``x_s`` the spacer opening (m) where
    the lumped armature's contact is (coupled mode from an opening)."""
    from .calibration import load_cell_flux, load_eddy
    from .lumped.coil import CoilParams
    from .lumped.coil_table import load_table_law
    from .lumped.eddy_cells import NO_EDDY

    c = _case(TRAIN)["coil"]
    eddy = NO_EDDY if cells is None else load_eddy(cells)
    flux = "coil" if cells is None else load_cell_flux(cells)
    law = None if table is None else load_table_law(table)
    law = law.shifted(x_s) if law is not None and x_s > 0 else law
    return CoilParams(c["N"], c["A_eq"], c["l"], c["x0"] + x_s, c["R_c"], c["m"], eddy, law, cell_flux=flux)


def fit_saturated(cells: int = 3, cell_flux: str = "coil"):
    """Fit ``cells`` cells on the training run over the B-H table; returns the Fit.

    ``cell_flux = "coil"``: the cells carry ``i - i_s(psi)`` driven by the coil's flux;
    ``"armature"``: ``i - i_a(psi_a(t), x(t))`` driven by the armature's flux
    (:func:`cosim.calibrate_case.armature_drive`, the table's leakage taken off).

    Parameters
    ----------
    cells : int
        Number of Foster cells.
    cell_flux : {"coil", "armature"}
        The flux the cells follow.
    """
    from .calibrate_case import armature_drive
    from .lumped.fit import fit_cells
    from .results import read_results

    fem = read_results(stored(TRAIN))
    N = float(_case(TRAIN)["coil"]["N"])
    if cell_flux == "armature":
        psi, i_st = armature_drive(TABLE_BH, fem["i"], fem["psi"], fem["x"])
    else:
        static = _coil(TABLE_BH, None)
        psi = fem["psi"]
        i_st = np.array([static.current(p / N, np.zeros(0), 0.0) for p in psi])
    return fit_cells(fem["time"], fem["i"], psi, N, cells, i_static=i_st)


def write_saturated(cells: int = 3, path: Path = CELLS_BH, cell_flux: str = "coil") -> Path:
    """Fit (:func:`fit_saturated`) and write the saturated-regime calibration TOML.

    Parameters
    ----------
    cells : int
        Number of Foster cells.
    path : Path
        Target file.
    cell_flux : {"coil", "armature"}
        The flux the cells follow (written as ``[eddy] cell_flux`` unless ``"coil"``).
    """
    from .results import atomic_path

    fit = fit_saturated(cells, cell_flux)
    fmt = lambda a: "[" + ", ".join(f"{v:.9g}" for v in a) + "]"  # noqa: E731
    cmd = f"selfsense validate --saturation --refit {cells}"
    flux = ""
    if cell_flux != "coil":
        cmd += f" --cell-flux {cell_flux}"
        flux = f'cell_flux = "{cell_flux}"   # driven by psi_a(t) = psi(t) - psi_l(x(t), i(t)) of the table\n'
    text = (
        f'source = "{cmd}"\n\n'
        "# Saturated-regime eddy cells of the solid armature: fitted on top of the\n"
        "# B-H static table data/fem/tables_bh.csv (coil.model = 'table') to the FEM 95 V\n"
        "# activation at contact from 21.6 mA (data/fem/cases/activation_bh.toml,\n"
        f"# {stored(TRAIN).relative_to(ROOT)}). For the B-H table coil during activation.\n\n"
        f"[eddy]\nR_e = {fmt(fit.R_e)}   # A/Wb\nG_e = {fmt(fit.G_e)}   # S\n{flux}"
        f"# time constants G_e/R_e (s): {fmt(fit.tau)}\n\n"
        f"[fit]\nrms_error_A = {fit.rms:.3g}\nmax_error_A = {fit.max_err:.3g}\n"
        f"i_range_A = {fit.i_range:.6g}\n"
    )
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return path


@dataclass
class SatRow:
    """One (run, coil, mode) comparison on a saturating activation."""

    run: str
    coil: str
    calibrated: bool
    metrics: dict
    armature: str = "solid"
    mode: str = "replay"

    def passed(self) -> bool:
        """Both bounds of :data:`BOUNDS` met, and the same held verdict (coupled)."""
        held = bool(self.metrics.get("held_same", True))
        return held and all(self.metrics[k] <= b for k, b in BOUNDS.items())


def _t_force(t, f, F: float) -> float:
    j = np.nonzero(f >= F)[0]
    if j.size == 0 or j[0] == 0:
        return math.nan
    k = j[0]
    return float(t[k - 1] + (t[k] - t[k - 1]) * (F - f[k - 1]) / (f[k] - f[k - 1]))


def _metrics(t, fem: dict, lum: dict, w, t_act: float) -> dict:
    """The metrics of one comparison over the window ``w`` (from the activation on):
    current RMS and largest error over the FEM's range, the time from ``t_act`` to
    ``f_m = F_ex`` (twice the FEM's stand-by force) and to 1400 N relative to the FEM's,
    the stand-by flux's error; ``x`` over the FEM's ``x_max`` and the held verdict when
    ``lum`` has its own ``x`` (coupled), else NaN."""
    from .validate import X_FAIL

    F = 2.0 * float(fem["f_m"][0])
    tw = t[w]
    fem_f, lum_f = fem["f_m"][w], lum["f_m"][w]
    tf, tf14 = _t_force(tw, fem_f, F), _t_force(tw, fem_f, F_EX)
    tl, tl14 = _t_force(tw, lum_f, F), _t_force(tw, lum_f, F_EX)
    di, span = lum["i"][w] - fem["i"][w], float(np.ptp(fem["i"][w]))
    m = {
        "i_nrmse": float(np.sqrt(np.mean(di**2)) / span),
        "i_max_over_range": float(np.abs(di).max() / span),
        "t_force_fem_s": tf - t_act,
        "t_force_lumped_s": tl - t_act,
        "t_force_rel": abs(tl - tf) / (tf - t_act) if math.isfinite(tl) else math.inf,
        "F_ex_N": F,
        "t_1400N_rel": abs(tl14 - tf14) / (tf14 - t_act) if math.isfinite(tf14) else math.nan,
        "psi0_rel": float(abs(lum["psi"][0] / fem["psi"][0] - 1)),
        "x_over_xmax": math.nan,
        "held_same": True,
    }
    if "x" in lum:
        m["x_over_xmax"] = float(np.abs(lum["x"][w] - fem["x"][w]).max() / fem["x"].max())
        m["held_same"] = bool((fem["x"].max() < X_FAIL) == (lum["x"].max() < X_FAIL))
    return m


def validate_saturation(runs=(TRAIN, HELD_OUT), coils=tuple(COILS)) -> list[SatRow]:
    """The lumped coils replayed (armature held) on the stored B-H activations.

    Parameters
    ----------
    runs : sequence of str
        Keys of :data:`RUNS`.
    coils : sequence of str
        Keys of :data:`COILS`.
    """
    from .fem_case import drive
    from .lumped.replay import replay
    from .results import read_results

    rows = []
    for run in runs:
        case = _case(run)
        fem = read_results(stored(run))
        t = fem["time"]
        t_act = float(case["solver"]["t_activate"])
        V, R = drive(case)
        for name in coils:
            lum = replay(_coil(*COILS[name]), t, fem["x"], V, R, breaks=(t_act,))
            m = _metrics(t, fem, lum, t >= t_act, t_act)
            # only the held-out run of the saturated-regime coil counts for the exit code
            rows.append(SatRow(run, name, name == "table_bh+cells_bh" and run == HELD_OUT, m))
    return rows


def recovery_stored(armature: str) -> Path:
    """Stored FEM curve of the B-H recovery for ``armature`` (``solid``, ``laminated``)."""
    return STORE / f"{RECOVERY}_{armature}.csv"


def fem_recovery(armature: str, write: bool = False) -> dict:
    """Run the moving B-H FEM of the recovery (``recovery_bh.toml``) for ``armature``
    (about 10 s on the loaded 2-core machine); with ``write`` also store it
    (:func:`recovery_stored`).

    Parameters
    ----------
    armature : str
        A key of :data:`RECOVERY_COILS`.
    write : bool
        Rewrite the stored curve.
    """
    from .fem_case import load_case

    case = load_case(RECOVERY_CASE, [f"materials.armature={armature}"])
    return _fem_curves(case, RECOVERY_COLUMNS, recovery_stored(armature) if write else None, metadata=False)


def validate_recovery(
    armatures=tuple(RECOVERY_COILS), modes=("replay", "coupled"), coils=None
) -> list[SatRow]:
    """The lumped coils of :data:`RECOVERY_COILS` on the stored moving B-H recoveries.

    Replay: the FEM's ``x(t)`` imposed, the window from the activation to the end;
    coupled: the monolithic reference (the coil's contact at the 100 um start opening),
    from the activation to the FEM's return to that opening. The first coil of each
    armature is its calibrated one (it counts for the exit code).

    Parameters
    ----------
    armatures : sequence of str
        Keys of :data:`RECOVERY_COILS`.
    modes : sequence of str
        ``replay`` and/or ``coupled``.
    coils : sequence of str, optional
        Only these coils of :data:`RECOVERY_COILS` (default all).
    """
    from .fem_case import drive, load_case
    from .lumped.replay import replay
    from .results import read_results
    from .validate import _coupled, window

    rows = []
    for arm in armatures:
        case = load_case(RECOVERY_CASE, [f"materials.armature={arm}"])
        fem = read_results(recovery_stored(arm))
        t = fem["time"]
        t_act, x_s = float(case["solver"]["t_activate"]), float(case["geometry"]["x"])
        t0 = float(case["solver"]["hold_until"])
        V, R = drive(case)
        for k, (name, (table, cells)) in enumerate(RECOVERY_COILS[arm].items()):
            if coils is not None and name not in coils:
                continue
            for mode in modes:
                if mode == "replay":
                    lum = replay(_coil(table, cells), t, fem["x"], V, R, breaks=(t_act,))
                else:
                    lum = _coupled(_coil(table, cells, x_s), case, t)
                    lum["x"] = lum["x"] + x_s
                w = window(t, fem, t0, x_s, mode == "coupled", t_act)[0] & (t >= t_act)
                rows.append(SatRow(RECOVERY, name, k == 0, _metrics(t, fem, lum, w, t_act), arm, mode))
    return rows


def _cell(v) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    return "" if math.isnan(v) else f"{v:.4g}"


def write_tables(rows, out: Path) -> tuple[Path, Path]:
    """Write ``saturation.csv`` and ``saturation.md`` of ``rows`` into ``out``.

    Parameters
    ----------
    rows : list of SatRow
    out : Path
        Folder.
    """
    from .results import atomic_path

    head = ["run", "armature", "mode", "coil", "calibrated", "passed", *METRICS]

    def cells(r):
        return [r.run, r.armature, r.mode, r.coil, _cell(r.calibrated), _cell(r.passed())] + [
            _cell(r.metrics[k]) for k in METRICS
        ]

    csv, md = out / "saturation.csv", out / "saturation.md"
    with atomic_path(csv) as tmp:
        tmp.write_text(",".join(head) + "\n" + "".join(",".join(cells(r)) + "\n" for r in rows))
    lines = [
        "# selfsense validate --saturation: 95 V activation with B-H materials",
        "",
        "Bounds: " + ", ".join(f"`{k}` <= {v:g}" for k, v in BOUNDS.items()) + f" (and the same held "
        f"verdict); training run {TRAIN}, held out {HELD_OUT} (armature held, replay) and {RECOVERY} "
        "(the moving recovery, replay and coupled); only the calibrated coils of the held-out runs "
        "count for the exit code.",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
    ]
    lines += ["| " + " | ".join(cells(r)) + " |" for r in rows]
    with atomic_path(md) as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    return csv, md
