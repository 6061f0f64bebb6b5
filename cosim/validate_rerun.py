"""``selfsense validate --rerun``: the held-out FEM runs computed again from their cases
(the separation from ``data/fem/cases/separation.toml``, the other profiles from
:data:`cosim.validate_profiles.PROFILES`) instead of read from their stored CSVs, one FEM
run per profile and armature variant, in this process or on Dask (:mod:`cosim.cluster`)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["separation", "rerun_separations", "profile_run", "rerun_profiles", "estimate_line"]


def separation(variant: str, overrides: Sequence[str] = ()) -> dict[str, np.ndarray]:
    """The FEM separation of one armature variant: ``time`` (s) and the ``results.csv``
    columns of ``selfsense fem run`` (SI units).

    Parameters
    ----------
    variant : str
        ``materials.armature`` (laminated, partial, solid).
    overrides : sequence of str
        More ``--set`` overrides of the case (after the variant).
    """
    from .fem_case import simulate
    from .validate_profiles import PROFILES, load_profile_case

    case = load_profile_case(PROFILES["separation"], variant, list(overrides))
    fr = simulate(case)
    return {"time": np.asarray(fr.time), **{k: np.asarray(v) for k, v in fr.table.items()}}


def rerun_separations(
    variants: Sequence[str], overrides: Sequence[str] = (), dask: dict | None = None, **kw
) -> dict[str, dict[str, np.ndarray]]:
    """:func:`separation` of every variant: variant -> columns.

    Parameters
    ----------
    variants : sequence of str
    overrides : sequence of str
        ``--set`` overrides of every run.
    dask : dict, optional
        ``{"scheduler": address or None, "workers": n}``; None: in this process.
    **kw
        ``progress``, ``log`` of :func:`rerun_profiles`.
    """
    runs = rerun_profiles([("separation", v) for v in variants], overrides, dask, **kw)
    return {v: runs[("separation", v)] for v in variants}


def profile_run(profile: str, variant: str, overrides: Sequence[str] = ()) -> dict[str, np.ndarray]:
    """The FEM run of one held-out profile and armature variant: ``time`` (s) and its
    columns (SI units); the separation with every ``results.csv`` column.

    Parameters
    ----------
    profile : str
        A name of :data:`cosim.validate_profiles.PROFILES`.
    variant : str
        ``materials.armature``.
    overrides : sequence of str
        More ``--set`` overrides of the case.
    """
    from .validate_profiles import PROFILES, fem_curves

    if profile == "separation":
        return separation(variant, overrides)
    return fem_curves(PROFILES[profile], variant, list(overrides))


def estimate_line(
    pairs: Sequence[tuple[str, str]], overrides: Sequence[str] = (), dask: dict | None = None
) -> str:
    """One line for stderr before the runs of :func:`rerun_profiles` start: their number,
    steps and estimated time, each run's mesh, assembly, factorisation and solve timed
    once per distinct mesh (:mod:`cosim.fem_estimate`), its steps at the measured costs.

    Parameters
    ----------
    pairs : sequence of (str, str)
        Profile names and armature variants.
    overrides : sequence of str
        ``--set`` overrides of every run.
    dask : dict, optional
        ``{"workers": n, ...}``: the runs shared by ``n`` workers (their start not counted).
    """
    import json

    from .fem_estimate import case_timings, steps_seconds
    from .validate_profiles import PROFILES, load_profile_case

    timed: dict[str, tuple[float, float, float, int]] = {}
    total, steps = 0.0, 0
    for p, v in pairs:
        case = load_profile_case(PROFILES[p], v, list(overrides))
        m = case["materials"]
        key = json.dumps([case["mesh"], case["geometry"], m["core_model"], m["armature_model"]], default=str)
        if key not in timed:
            timed[key] = case_timings(case)
        t_build, t_lu, t_solve, n_band = timed[key]
        s, n = steps_seconds(case, t_lu, t_solve, n_band)
        total, steps = total + t_build + s, steps + n
    workers = 1 if dask is None else min(len(pairs), dask.get("workers", 2))
    where = "" if dask is None else f" on {workers} workers"
    return (
        f"validate --rerun: {len(pairs)} FEM runs, {steps} steps{where}; about {total / workers:.2g} s "
        f"of FEM ({len(timed)} distinct meshes, each one factorisation and one solve timed; "
        "the lumped comparisons after them not counted)"
    )


def rerun_profiles(
    pairs: Sequence[tuple[str, str]],
    overrides: Sequence[str] = (),
    dask: dict | None = None,
    progress=None,
    log=None,
) -> dict[tuple[str, str], dict[str, np.ndarray]]:
    """:func:`profile_run` of every ``(profile, variant)`` pair: pair -> columns.

    Parameters
    ----------
    pairs : sequence of (str, str)
        Profile names and armature variants.
    overrides : sequence of str
        ``--set`` overrides of every run.
    dask : dict, optional
        ``{"scheduler": address or None, "workers": n}``; None: in this process.
    progress : callable, optional
        ``progress(fraction)`` of the runs done, after each run.
    log : callable, optional
        Called with the :func:`estimate_line` before the runs start (None: no estimate).
    """
    from .cluster import map_runs

    if log is not None:
        log(estimate_line(pairs, overrides, dask))
    args = [(p, v, list(overrides)) for p, v in pairs]
    done = (lambda k, n: progress(k / n)) if progress else None
    if dask is None:
        runs = map_runs(profile_run, args, local=True, progress=done)
    else:
        where = dask.get("scheduler"), dask.get("workers", 2)
        runs = map_runs(profile_run, args, *where, name="selfsense-validate", progress=done)
    return dict(zip([tuple(p) for p in pairs], runs))
