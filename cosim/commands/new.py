"""``selfsense new scenario|fem-case|sweep NAME``: a commented template written from the
schema (every key with its default, meaning, unit and range), ready to edit; it loads
back as the defaults. An existing file is never overwritten."""

from __future__ import annotations

from pathlib import Path

__all__ = ["register", "run", "KINDS"]

KINDS = ("scenario", "fem-case", "sweep")


def register(sub) -> None:
    p = sub.add_parser(
        "new", help="write a commented template: scenario, FEM case or sweep", description=__doc__
    )
    p.add_argument("kind", choices=KINDS, help="what to write")
    p.add_argument("name", help="file to write (.toml added when missing)")
    p.set_defaults(func=run)


def render(kind: str) -> str:
    """The template text of ``kind``."""
    from ..template import template

    if kind == "scenario":
        from ..scenario import SCENARIO_SPEC

        return template(SCENARIO_SPEC, "selfsense scenario (docs/scenarios.md): selfsense run|reference FILE")
    if kind == "fem-case":
        from ..fem_case import FEM_SPEC

        return template(FEM_SPEC, "selfsense FEM case (docs/fem-cases.md): selfsense fem run|static FILE")
    from ..sweep import SWEEP_SPEC
    from ..template import toml_value
    from ..thesis_data import DATA

    spec = {"sweep": {k: v for k, v in SWEEP_SPEC["sweep"].items() if k not in ("scenario", "outputs")}}
    scenario = toml_value(str(DATA / "scenarios" / "ul1034_35in.toml"))
    head = (
        "[sweep]\n# scenario file, relative to this sweep file (required)\n"
        f"scenario = {scenario}\n"
        "# summary keys tabulated in sweep.csv\n"
        'outputs = ["t_detect", "t_safe", "x_max", "held"]\n'
    )
    body = template(spec, "selfsense sweep (docs/sweeps.md): selfsense sweep FILE")
    body = body.replace("[sweep]\n", head, 1)
    return body + (
        '[parameters]\n# "section.key" = [values]: every scenario key of docs/scenarios.md\n'
        '"circuit.V_up" = [60.0, 95.0]\n'
    )


def run(args) -> int:
    from ..errors import UserError

    path = Path(args.name)
    if path.suffix != ".toml":
        path = path.with_name(path.name + ".toml")
    if path.exists():
        raise UserError(f"{path}: exists already; choose another name (nothing was written)")
    if not path.parent.is_dir():
        raise UserError(f"{path}: no folder {path.parent}")
    path.write_text(render(args.kind))
    print(f"wrote {path}")
    return 0
