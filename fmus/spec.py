"""The single spec of a model FMU: ``fmus/models/<name>/model.toml``.

A spec lists the model's variables in order; ``fmus.generate`` turns it into the
``modelDescription.xml`` and the C value-reference header ``vars.h``. Keys of a variable:

``name``, ``type`` (``Real`` | ``Integer`` | ``Boolean`` | ``String``, default ``Real``),
``causality`` (``parameter`` | ``input`` | ``output``), ``start`` (parameters and inputs),
``unit`` (Real), ``min``/``max`` with ``min_open``/``max_open`` (Real: open bounds are
checked by the runtime; FMI 2.0 bounds are inclusive, so the XML leaves an open bound
out), ``codes`` (Integer enums: a table ``{word = code}``, documented in the
description), ``size`` (parameters of any type: an array ``name[1] .. name[size]``),
``depends`` (outputs: the inputs with direct feedthrough at the same communication
point; default none), ``variability`` (``discrete`` for piecewise-constant Real
outputs), ``description`` and ``scenario`` (parameters: the scenario key,
``"section.key"``, whose value this parameter takes; the application derives that key's
type, unit, range, default and doc from this variable, see ``cosim/fmu_keys.py``).
``[model] sources`` lists shared C files (paths relative to ``fmus/``, e.g.
``arm/armdyn.c``) copied flat into the FMU's ``sources/`` and compiled with the model.
"""

from __future__ import annotations

import hashlib
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from .errors import SpecError

__all__ = ["Variable", "ModelSpec", "load_spec", "MODELS_DIR"]

MODELS_DIR = Path(__file__).parent / "models"
TYPES = ("Real", "Integer", "Boolean", "String")
CAUSALITIES = ("parameter", "input", "output")
_KEYS = {
    "name",
    "type",
    "causality",
    "start",
    "unit",
    "min",
    "max",
    "min_open",
    "max_open",
    "codes",
    "size",
    "depends",
    "variability",
    "description",
    "scenario",
}


@dataclass
class Variable:
    """One scalar variable of the FMU (arrays are expanded into scalars).

    Parameters
    ----------
    name : str
        FMI name (``R_e[2]`` for an element of an array).
    type : {"Real", "Integer", "Boolean", "String"}
        FMI type.
    causality : str
        FMI causality (``parameter``, ``input``, ``output``, ``local``).
    description : str
        Text of the ``description`` attribute.
    start : object
        Start value (``None``: none).
    unit : str, optional
        Unit name, one of :data:`fmus.generate.UNITS`.
    min, max : float, optional
        Bounds of the value, in ``unit``.
    min_open, max_open : bool
        Whether a bound itself is excluded (checked by the runtime; the XML carries the
        closed hull).
    codes : dict, optional
        ``{word: code}`` of an Integer enum.
    depends : list of str
        Names of the variables an output depends on (``Dependencies``).
    variability : str
        FMI variability (empty: the FMI default for the causality).
    vr : int
        Value reference, numbered per type from 0.
    index : int
        1-based position in ``ModelVariables``.
    scenario : str
        The scenario key (``section.key``) this parameter takes, or empty.
    """

    name: str
    type: str
    causality: str
    description: str = ""
    start: object = None
    unit: str | None = None
    min: float | None = None
    max: float | None = None
    min_open: bool = False
    max_open: bool = False
    codes: dict | None = None
    depends: list = field(default_factory=list)
    variability: str = ""
    scenario: str = ""  # the scenario key "section.key" this parameter takes (or "")
    vr: int = 0  # value reference, numbered per type from 0
    index: int = 0  # 1-based position in ModelVariables

    @property
    def c_name(self) -> str:
        """Identifier of the value reference in vars.h (``R_e[2]`` -> ``VR_R_e_2``)."""
        return "VR_" + self.name.replace("[", "_").replace("]", "")


@dataclass
class ModelSpec:
    """A parsed model spec.

    Parameters
    ----------
    name : str
        Model name (the FMU's ``modelIdentifier``).
    description : str
        One-line description.
    path : Path
        The ``model.toml`` it was read from.
    variables : list of Variable
        Every scalar variable, in ``ModelVariables`` order.
    step_size : float
        Default communication step, s (``DefaultExperiment``).
    stop_time : float
        Default stop time, s (``DefaultExperiment``).
    max_output_derivative_order : int
        ``maxOutputDerivativeOrder`` of the co-simulation capabilities.
    can_interpolate_inputs : bool
        ``canInterpolateInputs`` of the co-simulation capabilities.
    resources : list of str
        Files copied into the FMU's ``resources/``.
    sources : list of str
        Shared C files (paths relative to ``fmus/``) copied into the FMU's ``sources/``;
        the ``.c`` ones are compiled with the model.
    """

    name: str
    description: str
    path: Path
    variables: list
    step_size: float = 1e-4
    stop_time: float = 0.1
    max_output_derivative_order: int = 0
    can_interpolate_inputs: bool = False
    resources: list = field(default_factory=list)
    sources: list = field(default_factory=list)

    @property
    def extra_c_files(self) -> list:
        """File names of the shared C sources (``[model] sources``) compiled with the model."""
        return [Path(s).name for s in self.sources if s.endswith(".c")]

    @property
    def guid(self) -> str:
        """Deterministic GUID: a hash of the spec text (changes with the interface)."""
        h = hashlib.sha256(self.path.read_bytes()).hexdigest()
        return f"{{{h[:8]}-{h[8:12]}-{h[12:16]}-{h[16:20]}-{h[20:32]}}}"

    def of_type(self, typ: str) -> list:
        """Variables of one FMI type, in value-reference order.

        Parameters
        ----------
        typ : {"Real", "Integer", "Boolean", "String"}
            FMI type.
        """
        return [v for v in self.variables if v.type == typ]

    def by_name(self, name: str) -> Variable:
        """The variable called ``name`` (KeyError if there is none).

        Parameters
        ----------
        name : str
            FMI name of the variable.
        """
        for v in self.variables:
            if v.name == name:
                return v
        raise KeyError(name)

    def size(self, name: str) -> int:
        """Number of elements of the array variable ``name`` (``name[1] .. name[size]``).

        Parameters
        ----------
        name : str
            Base name of the array, e.g. ``"R_e"``.
        """
        return sum(1 for v in self.variables if v.name.startswith(name + "["))

    @property
    def model_dir(self) -> Path:
        """The folder of the model (spec, C callbacks, readme, reference CSV)."""
        return self.path.parent


def _number(path, name, key, value, typ):
    if typ == "Integer":
        if isinstance(value, bool) or not isinstance(value, int):
            raise SpecError(path, f"variable {name}: {key} = {value!r} must be an integer")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SpecError(path, f"variable {name}: {key} = {value!r} must be a finite number")
    return float(value)


def _variable(path, raw, k):
    if not isinstance(raw, dict) or "name" not in raw:
        raise SpecError(path, f"variable {k + 1}: needs a table with a name")
    name = raw["name"]
    unknown = set(raw) - _KEYS
    if unknown:
        raise SpecError(path, f"variable {name}: unknown key(s) {sorted(unknown)}; allowed {sorted(_KEYS)}")
    typ = raw.get("type", "Real")
    if typ not in TYPES:
        raise SpecError(path, f"variable {name}: type = {typ!r}, allowed {TYPES}")
    caus = raw.get("causality")
    if caus not in CAUSALITIES:
        raise SpecError(path, f"variable {name}: causality = {caus!r}, allowed {CAUSALITIES}")
    if caus != "output" and "start" not in raw:
        raise SpecError(path, f"variable {name}: a {caus} needs a start value")
    if caus == "output" and "start" in raw:
        raise SpecError(path, f"variable {name}: outputs are calculated; remove start")
    scen = raw.get("scenario", "")
    if scen and (
        caus != "parameter"
        or "size" in raw
        or not isinstance(scen, str)
        or len(scen.split(".")) != 2
        or not all(scen.split("."))
    ):
        raise SpecError(
            path, f"variable {name}: scenario = {scen!r} needs a scalar parameter and a key 'section.key'"
        )
    if typ == "String" and caus != "parameter":
        raise SpecError(path, f"variable {name}: String variables must be parameters")
    size = raw.get("size")
    names = [name] if size is None else [f"{name}[{i + 1}]" for i in range(int(size))]
    starts = raw.get("start")
    if size is not None and not isinstance(starts, list):
        starts = [starts] * len(names)
    if size is not None and len(starts) != len(names):
        raise SpecError(path, f"variable {name}: {len(starts)} start values for size {size}")
    out = []
    for j, nm in enumerate(names):
        st = starts[j] if size is not None else starts
        v = Variable(
            name=nm,
            type=typ,
            causality=caus,
            description=raw.get("description", ""),
            unit=raw.get("unit"),
            depends=list(raw.get("depends", [])),
            variability=raw.get("variability", ""),
            codes=raw.get("codes"),
            scenario=raw.get("scenario", ""),
        )
        if st is not None:
            if typ == "Boolean":
                if not isinstance(st, bool):
                    raise SpecError(path, f"variable {nm}: start must be true or false")
                v.start = st
            elif typ == "String":
                if not isinstance(st, str):
                    raise SpecError(path, f"variable {nm}: start must be a string")
                v.start = st
            else:
                v.start = _number(path, nm, "start", st, typ)
        for key in ("min", "max"):
            if key in raw:
                setattr(v, key, _number(path, nm, key, raw[key], typ))
        v.min_open = bool(raw.get("min_open", False))
        v.max_open = bool(raw.get("max_open", False))
        if v.codes is not None:
            if typ != "Integer" or not v.codes:
                raise SpecError(path, f"variable {nm}: codes need an Integer variable")
            v.min = min(v.codes.values()) if v.min is None else v.min
            v.max = max(v.codes.values()) if v.max is None else v.max
        if v.start is not None and typ in ("Real", "Integer"):
            lo_ok = v.min is None or (v.start > v.min if v.min_open else v.start >= v.min)
            hi_ok = v.max is None or (v.start < v.max if v.max_open else v.start <= v.max)
            if not (lo_ok and hi_ok):
                raise SpecError(path, f"variable {nm}: start {v.start} outside [{v.min}, {v.max}]")
        out.append(v)
    return out


def load_spec(name_or_path) -> ModelSpec:
    """Read and check a spec: a model name (``"coil"``) or the path of a model.toml.

    Parameters
    ----------
    name_or_path : str or Path
        A model name (a folder of ``fmus/models``) or the path of a ``model.toml``.

    Examples
    --------
    >>> spec = load_spec("coil")
    >>> spec.by_name("R_c").causality
    'parameter'
    """
    path = Path(name_or_path)
    if not path.suffix:
        path = MODELS_DIR / str(name_or_path) / "model.toml"
    if not path.is_file():
        raise SpecError(path, "no such spec file")
    with open(path, "rb") as fh:
        try:
            raw = tomllib.load(fh)
        except tomllib.TOMLDecodeError as exc:
            raise SpecError(path, f"not valid TOML: {exc}") from None
    model = raw.get("model", {})
    if "name" not in model:
        raise SpecError(path, "[model] needs a name")
    variables = []
    for k, rv in enumerate(raw.get("variables", [])):
        variables.extend(_variable(path, rv, k))
    seen = set()
    for v in variables:
        if v.name in seen:
            raise SpecError(path, f"variable {v.name} is defined twice")
        seen.add(v.name)
    counters = dict.fromkeys(TYPES, 0)
    for i, v in enumerate(variables):
        v.vr = counters[v.type]
        counters[v.type] += 1
        v.index = i + 1
    inputs = {v.name for v in variables if v.causality == "input"}
    for v in variables:
        if v.depends and v.causality != "output":
            raise SpecError(path, f"variable {v.name}: depends is for outputs")
        for d in v.depends:
            if d not in inputs:
                raise SpecError(path, f"variable {v.name}: depends on {d!r}, which is not an input")
    exp = raw.get("experiment", {})
    return ModelSpec(
        name=model["name"],
        description=model.get("description", ""),
        path=path,
        variables=variables,
        step_size=float(exp.get("step_size", 1e-4)),
        stop_time=float(exp.get("stop_time", 0.1)),
        max_output_derivative_order=int(model.get("max_output_derivative_order", 0)),
        can_interpolate_inputs=bool(model.get("can_interpolate_inputs", False)),
        resources=list(model.get("resources", [])),
        sources=list(model.get("sources", [])),
    )
