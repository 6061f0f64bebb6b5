"""Export a scenario's system as an SSP 1.0 file (``.ssp``) that other SSP tools run.

The archive holds ``SystemStructure.ssd`` (the four components, their connectors and
the connections of :data:`cosim.fmu_system.CONNECTIONS`), the FMUs under
``resources/`` and, for each component, its scenario parameters as
``resources/<instance>.ssv``, bound at the component (``ssd:Component/
ssd:ParameterBindings``, parameter names are the FMU's variable names). That is the SSP
1.0 form libcosim's loader applies (it reads component-level bindings only) and
OMSimulator reads too. The initial values of the connected inputs are in the parameter
sets too, so an SSP tool initialises the coil in the scenario's stand-by state. Every
rule of a scenario lives in the FMUs (the circuit's ``restore = "flux"`` reads the
coil's ``psi``; ``t_trigger`` is a circuit parameter), so every scenario exports.

Note on ``fmpy.ssp.simulate_ssp`` (FMPy 0.3): it ignores the SSD's parameter bindings
(pass :func:`fmpy_parameter_set` as ``parameter_set``), reads Boolean parameter values
as ``value != 0.0`` (so ``"false"`` is true; our lock exports only true Booleans for
the scenarios its test runs), sets every connected input to 0 during the first step,
passes no input derivatives, and labels each row with the time at the start of the step
whose end values it holds. ``cosim.master.cosimulate(..., compat="fmpy-ssp")``
reproduces those conventions for the comparison test.
"""

from __future__ import annotations

import zipfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

from .fmu_system import INSTANCES, lock_system
from .results import atomic_path

__all__ = ["export_ssp", "parameter_file", "fmpy_parameter_set"]
_NS = (
    'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" '
    'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
    'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"'
)


def _type_of(md, name):
    return next(v.type for v in md.modelVariables if v.name == name)


def _value_xml(typ, value) -> str:
    if typ == "Real":
        return f'<ssv:Real value="{float(value)!r}"/>'
    if typ in ("Integer", "Enumeration"):
        return f'<ssv:Integer value="{int(value)}"/>'
    if typ == "Boolean":
        return f'<ssv:Boolean value="{"true" if value else "false"}"/>'
    return f"<ssv:String value={quoteattr(str(value))}/>"


def parameter_file(instance: str) -> str:
    """Path inside the SSP of the parameter set bound to component ``instance``."""
    return f"resources/{instance}.ssv"


def _component_xml(name: str, md) -> str:
    conns = []
    for v in md.modelVariables:
        tag = {"Real": "Real", "Integer": "Integer", "Boolean": "Boolean"}.get(v.type)
        if v.causality in ("input", "output") and tag:
            conns.append(
                f'          <ssd:Connector name="{v.name}" kind="{v.causality}"><ssc:{tag}/></ssd:Connector>'
            )
    return (
        f'      <ssd:Component name="{name}" source="resources/{name}.fmu" '
        f'type="application/x-fmu-sharedlibrary">\n        <ssd:Connectors>\n'
        + "\n".join(conns)
        + "\n        </ssd:Connectors>\n        <ssd:ParameterBindings>\n"
        f'          <ssd:ParameterBinding source="{parameter_file(name)}"/>\n'
        "        </ssd:ParameterBindings>\n      </ssd:Component>"
    )


def _ssv_xml(name: str, values: dict, md) -> str:
    params = [
        f"    <ssv:Parameter name={quoteattr(var)}>{_value_xml(_type_of(md, var), v)}</ssv:Parameter>"
        for var, v in values.items()
    ]
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet {_NS} version="1.0" name={quoteattr(name)}>
  <ssv:Parameters>
{chr(10).join(params)}
  </ssv:Parameters>
</ssv:ParameterSet>
"""


def export_ssp(
    sc: dict, fmus: dict, path: str | Path, where: str = "scenario", initial_inputs: dict | None = None
) -> Path:
    """Write the scenario's system as an SSP file.

    Parameters
    ----------
    sc : dict
        Checked scenario.
    fmus : dict
        ``{instance: path of its .fmu}``.
    path : path-like
        The ``.ssp`` file to write (atomically).
    initial_inputs : dict, optional
        ``{"instance.input": value}`` start values of connected inputs; by default the
        scenario's stand-by drive of the coil (``V_th = V_sup``, ``R_th = Z_x``).

    """
    from fmpy import read_model_description

    system = lock_system(sc, where)
    mds = {n: read_model_description(str(fmus[n]), validate=False) for n in INSTANCES}
    inputs = {"coil.V_th": sc["circuit"]["V_sup"], "coil.R_th": sc["circuit"]["Z_x"]}
    inputs.update(initial_inputs or {})
    values = {n: dict(system.params[n]) for n in INSTANCES}
    for full, v in inputs.items():
        inst, var = full.split(".", 1)
        values[inst][var] = v
    links = "\n".join(
        f'      <ssd:Connection startElement="{a}" startConnector="{ao}" endElement="{b}" '
        f'endConnector="{bi}"/>'
        for (a, ao), (b, bi) in ((c.src, c.dst) for c in system.connections)
    )
    title = quoteattr(sc["meta"]["title"] or "EM lock")
    ssd = f'''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription {_NS} version="1.0" name={title}>
  <ssd:System name="lock">
    <ssd:Elements>
{chr(10).join(_component_xml(n, mds[n]) for n in INSTANCES)}
    </ssd:Elements>
    <ssd:Connections>
{links}
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0.0" stopTime="{sc["run"]["stop_time"]!r}"/>
</ssd:SystemStructureDescription>
'''
    path = Path(path)
    with atomic_path(path) as tmp:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("SystemStructure.ssd", ssd)
            for n in INSTANCES:
                z.writestr(parameter_file(n), _ssv_xml(n, values[n], mds[n]))
                z.write(fmus[n], f"resources/{n}.fmu")
    return path


def fmpy_parameter_set(ssp: str | Path):
    """The component parameter sets of an exported SSP as one ``fmpy.ssp`` ParameterSet with
    names ``instance.variable``, the form ``fmpy.ssp.simulate_ssp(parameter_set=...)`` takes
    (it does not apply the SSD's bindings itself)."""
    from fmpy.ssp.ssd import ParameterSet, read_ssd, read_ssv

    merged = ParameterSet(name="scenario")
    for comp in read_ssd(str(ssp)).system.elements:
        for binding in comp.parameterBindings:
            for p in read_ssv(str(ssp), binding.source).parameters:
                p.name = f"{comp.name}.{p.name}"
                merged.parameters.append(p)
    return merged
