"""Export a scenario's system as an SSP 1.0 file (``.ssp``) that ``fmpy.ssp`` reads.

The archive holds ``SystemStructure.ssd`` (the four components, their connectors and
the connections of :data:`cosim.fmu_system.CONNECTIONS`), the FMUs under
``resources/`` and the scenario's parameters as ``resources/parameters.ssv`` (bound at
the system level; names ``instance.variable``). The initial values of the connected
inputs are in the parameter set too, so an SSP tool initialises the coil in the
scenario's stand-by state. Every rule of a scenario lives in the FMUs (the circuit's
``restore = "flux"`` reads the coil's ``psi``; ``t_trigger`` is a circuit parameter), so
every scenario exports.

Note on ``fmpy.ssp.simulate_ssp`` (FMPy 0.3): it ignores the SSD's parameter bindings
(pass ``read_ssv(ssp, "resources/parameters.ssv")`` as ``parameter_set``), reads
Boolean parameter values as ``value != 0.0`` (so ``"false"`` is true; our lock exports
only true Booleans for its shipped scenarios), sets every connected input to 0 during
the first step, passes no input derivatives, and labels each row with the time at the
start of the step whose end values it holds. ``cosim.master.cosimulate(...,
compat="fmpy-ssp")`` reproduces those conventions for the comparison test.
"""

from __future__ import annotations

import zipfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

from .fmu_system import INSTANCES, lock_system
from .results import atomic_path

__all__ = ["export_ssp", "PARAMETERS"]

PARAMETERS = "resources/parameters.ssv"
_NS = ('xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" '
       'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
       'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"')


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


def export_ssp(sc: dict, fmus: dict, path: str | Path, where: str = "scenario",
               initial_inputs: dict | None = None) -> Path:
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
    comps = []
    for n in INSTANCES:
        conns = []
        for v in mds[n].modelVariables:
            if v.causality in ("input", "output"):
                tag = {"Real": "Real", "Integer": "Integer", "Boolean": "Boolean"}.get(v.type)
                if tag:
                    conns.append(f'          <ssd:Connector name="{v.name}" kind="{v.causality}">'
                                 f'<ssc:{tag}/></ssd:Connector>')
        comps.append(f'      <ssd:Component name="{n}" source="resources/{n}.fmu" '
                     f'type="application/x-fmu-sharedlibrary">\n        <ssd:Connectors>\n'
                     + "\n".join(conns) + "\n        </ssd:Connectors>\n      </ssd:Component>")
    links = "\n".join(f'      <ssd:Connection startElement="{a}" startConnector="{ao}" endElement="{b}" '
                      f'endConnector="{bi}"/>' for (a, ao), (b, bi) in ((c.src, c.dst) for c in system.connections))
    title = quoteattr(sc["meta"]["title"] or "EM lock")
    ssd = f'''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription {_NS} version="1.0" name={title}>
  <ssd:System name="lock">
    <ssd:ParameterBindings>
      <ssd:ParameterBinding source="{PARAMETERS}"/>
    </ssd:ParameterBindings>
    <ssd:Elements>
{chr(10).join(comps)}
    </ssd:Elements>
    <ssd:Connections>
{links}
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0.0" stopTime="{sc['run']['stop_time']!r}"/>
</ssd:SystemStructureDescription>
'''
    params = []
    values = {f"{n}.{k}": v for n in INSTANCES for k, v in system.params[n].items()}
    values.update(inputs)
    for full, v in values.items():
        inst, var = full.split(".", 1)
        params.append(f'    <ssv:Parameter name={quoteattr(full)}>{_value_xml(_type_of(mds[inst], var), v)}'
                      "</ssv:Parameter>")
    ssv = f'''<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet {_NS} version="1.0" name="scenario">
  <ssv:Parameters>
{chr(10).join(params)}
  </ssv:Parameters>
</ssv:ParameterSet>
'''
    path = Path(path)
    with atomic_path(path) as tmp:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("SystemStructure.ssd", ssd)
            z.writestr(PARAMETERS, ssv)
            for n in INSTANCES:
                z.write(fmus[n], f"resources/{n}.fmu")
    return path
