"""The held-out FEM profiles of ``selfsense validate`` and their stored curves.

Each profile is a FEM case (``data/fem/cases``) with overrides, run with the armature
moving on the case's own mesh (the shipped default mesh, 5302 unknowns, 7-15 s a run),
and stored as a small CSV (:data:`STORED_COLUMNS`) under ``data/fem/validation/`` so that
the comparison against the lumped coils costs no FEM time; :func:`regenerate` reruns the
FEM and rewrites them (``selfsense validate --regenerate``), and a slow test checks that
the stored curves are reproduced. The 16 N separation keeps its shipped
``data/fem/separation_<variant>.csv`` (the Figs 5.9-5.13 runs, all columns).

The capacitor and inductor recoveries (``recovery_cap_12ms``, ``recovery_ind_*_12ms``)
run the moving FEM with the lumped model's circuits (:mod:`fem.moving_drive`), for the
laminated and the solid armature.

No fit saw any of these runs: the solid armature's cells (``data/calibration/
fem_solid.toml``) come from the held switch-on at contact and a 45 N separation from a
held 50 um opening (``data/fem/cases/training_motion.toml``), the static table from
magnetostatic solves.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

__all__ = [
    "PROFILES",
    "Profile",
    "STORED_COLUMNS",
    "stored_path",
    "fem_curves",
    "case_curves",
    "regenerate",
    "load_profile_case",
    "STEP",
]

ROOT = Path(__file__).resolve().parents[1]
FEM_DIR = ROOT / "data" / "fem"
CASES = FEM_DIR / "cases"
STORE = FEM_DIR / "validation"
#: columns kept in the stored FEM curves (SI; results.csv of ``fem run``)
STORED_COLUMNS = ("i", "V_sens", "psi", "x", "v", "f_m", "F_ex", "x_eddy")
#: FEM time step of the held-out profiles (s), step-converged: halving it changes i, x and
#: V_sens by at most 0.03 % of their ranges on every profile (the cases' own 2e-4 s: up to
#: 0.37 %; benchmarks/validate_step_convergence.py, docs/validation.md)
STEP = 5e-5


@dataclass(frozen=True)
class Profile:
    """One held-out FEM profile.

    Attributes
    ----------
    name : str
        Profile name (``selfsense validate --profiles``).
    case : str
        FEM case file under ``data/fem/cases``.
    overrides : tuple of str
        ``--set`` overrides of the case (besides ``materials.armature``).
    variants : tuple of str
        Armatures the profile is run for.
    title : str
        One line for tables and plots.
    """

    name: str
    case: str
    overrides: tuple[str, ...]
    variants: tuple[str, ...]
    title: str


_LS = ("laminated", "partial", "solid")
_LSOL = ("laminated", "solid")
#: the recovery at 12 ms by the capacitor and the supplementary inductor (the lumped
#: model's circuits, fem.moving_drive): name, overrides, title
_CIRCUITS = (
    (
        "recovery_cap_12ms",
        ("circuit.activation=capacitor", "circuit.C=5e-4", "circuit.V_C0=0.0"),
        "16 N separation recovered at 12 ms by 95 V through 500 uF",
    ),
    *(
        (
            f"recovery_ind_{rule}_12ms",
            ("circuit.activation=inductor", "circuit.L_s=0.1", "circuit.i_2=0.5", f"circuit.junction={rule}"),
            f"16 N separation recovered at 12 ms by 0.1 H at 0.5 A ({rule} junction)",
        )
        for rule in ("flux", "energy")
    ),
)
PROFILES: dict[str, Profile] = {
    p.name: p
    for p in (
        Profile(
            "separation",
            "separation.toml",
            (),
            ("laminated", "partial", "solid"),
            "16 N separation from a held 100 um opening",
        ),
        Profile("contact_1100", "separation_contact_1100.toml", (), _LS, "16 N from contact, Z_x = 1100 ohm"),
        Profile("contact_3000", "separation_contact_3000.toml", (), _LS, "16 N from contact, Z_x = 3000 ohm"),
        Profile("step_60N", "step_60N.toml", (), _LS, "Table 5.3 60 N step from contact, Z_x = 700 ohm"),
        *(
            Profile(
                f"recovery_{ms}ms",
                "recovery.toml",
                (f"solver.t_activate={ms * 1e-3:g}",),
                _LS,
                f"16 N separation recovered by 95 V at {ms} ms",
            )
            for ms in (8, 12, 16)
        ),
        Profile("ul_ramp_50mA", "ul_ramp_50mA.toml", (), _LS, "30 N/ms ramp from contact at 50 mA"),
        *(
            Profile(name, "recovery.toml", ("solver.t_activate=0.012", *sets), _LSOL, title)
            for name, sets, title in _CIRCUITS
        ),
    )
}


def load_profile_case(profile: Profile, variant: str, extra=()) -> dict:
    """The FEM case of ``profile`` for armature ``variant`` (plus ``extra`` overrides), at
    the step :data:`STEP` (the separation: its case's).

    Parameters
    ----------
    profile : Profile
    variant : str
        ``laminated``, ``partial`` or ``solid``.
    extra : sequence of str
        Further ``--set`` overrides (e.g. a coarser mesh).
    """
    from .fem_case import load_case

    # the shipped separation keeps its case's step (its stored curve: the Figs 5.9-5.13
    # run; halving the step changes it by 0.013 % of the range)
    step = [] if profile.name == "separation" else [f"solver.step={STEP:g}"]
    over = [*step, *profile.overrides, f"materials.armature={variant}", *extra]
    return load_case(CASES / profile.case, over)


def stored_path(profile: Profile, variant: str) -> Path:
    """The stored FEM curve of ``profile`` and ``variant`` (CSV, ``results.csv`` layout)."""
    if profile.name == "separation":
        return FEM_DIR / f"separation_{variant}.csv"
    return STORE / f"{profile.name}_{variant}.csv"


def fem_curves(profile: Profile, variant: str, extra=()) -> dict:
    """Run the FEM of ``profile`` for ``variant``; ``{"time": ..., column: ...}`` (SI) with
    the columns of :data:`STORED_COLUMNS`.

    Parameters
    ----------
    profile : Profile
    variant : str
        Armature variant.
    extra : sequence of str
        Further ``--set`` overrides of the case.
    """
    return case_curves(load_profile_case(profile, variant, extra))


def case_curves(case: dict, columns=STORED_COLUMNS) -> dict:
    """Run the FEM of a loaded ``case``; ``{"time": ..., column: ...}`` (SI) of ``columns``
    (default :data:`STORED_COLUMNS`). An interrupted run raises ``KeyboardInterrupt``.

    Parameters
    ----------
    case : dict
        A FEM case (:func:`cosim.fem_case.load_case`).
    columns : sequence of str
        ``results.csv`` columns to keep.
    """
    from .fem_case import simulate

    fr = simulate(case)
    if fr.interrupted:
        raise KeyboardInterrupt
    return {"time": fr.time, **{k: fr.table[k] for k in columns}}


def regenerate(names=None, out: Path | None = None, log=print, variants=None) -> list[Path]:
    """Rerun the FEM of the profiles ``names`` (default all but the shipped separation)
    and write their stored curves under ``out`` (default ``data/fem/validation``).

    Parameters
    ----------
    names : sequence of str, optional
        Profile names.
    out : Path, optional
        Target folder.
    log : callable
        Called with one line per written file.
    variants : sequence of str, optional
        Only these armatures (default each profile's all).
    """
    from .results import write_results

    names = [n for n in PROFILES if n != "separation"] if names is None else list(names)
    paths = []
    for n in names:
        p = PROFILES[n]
        for v in [v for v in p.variants if variants is None or v in variants]:
            c = fem_curves(p, v)
            target = stored_path(p, v) if out is None else Path(out) / stored_path(p, v).name
            target.parent.mkdir(parents=True, exist_ok=True)
            write_results(target, c["time"], {k: c[k] for k in STORED_COLUMNS}, metadata=False)
            paths.append(target)
            log(f"    {target}")
    return paths
