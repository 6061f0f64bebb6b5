"""Export the arm system (``arm_plant`` + ``arm_controller``, :mod:`cosim.arm_system`) as
an SSP 1.0 file (``.ssp``) that ``fmpy.ssp`` reads.

The archive holds ``SystemStructure.ssd`` (the two components, their connectors and the
connection table), the FMUs under ``resources/`` and the parameters as
``resources/parameters.ssv`` (names ``instance.variable``), with the initial values of
the connected inputs (the controller's ``q``, ``qd`` at the start posture). Booleans
appear only when true (FMPy 0.3's ``simulate_ssp`` reads ``"false"`` as true). The
lock's exporter is :mod:`cosim.ssp`; this one mirrors its layout for the arm.

Note on ``fmpy.ssp.simulate_ssp`` (FMPy 0.3): it sets every connected input to 0 during
the first step (so a regulator's first gain update sees q = 0), passes no input
derivatives and holds the torques over each step: first order, like the held-input
master of ``tests/fmus/arm_master.py`` apart from the first step.
"""

from __future__ import annotations

import zipfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

from .results import atomic_path

__all__ = ["export_arm_ssp", "PARAMETERS", "FMU_OF"]

PARAMETERS = "resources/parameters.ssv"
#: the FMU model of each instance of the arm system
FMU_OF = {"plant": "arm_plant", "controller": "arm_controller"}
_NS = (
    'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" '
    'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
    'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"'
)
_TAG = {"Real": "Real", "Integer": "Integer", "Boolean": "Boolean"}


def _value_xml(typ, value) -> str:
    if typ == "Real":
        return f'<ssv:Real value="{float(value)!r}"/>'
    if typ == "Integer":
        return f'<ssv:Integer value="{int(value)}"/>'
    return f'<ssv:Boolean value="{"true" if value else "false"}"/>'


def _component(name, md) -> str:
    conns = [
        f'          <ssd:Connector name="{v.name}" kind="{v.causality}"><ssc:{_TAG[v.type]}/></ssd:Connector>'
        for v in md.modelVariables
        if v.causality in ("input", "output") and v.type in _TAG
    ]
    return (
        f'      <ssd:Component name="{name}" source="resources/{name}.fmu" '
        f'type="application/x-fmu-sharedlibrary">\n        <ssd:Connectors>\n'
        + "\n".join(conns)
        + "\n        </ssd:Connectors>\n      </ssd:Component>"
    )


def export_arm_ssp(system: dict, fmus: dict, path: str | Path, title: str = "planar arm") -> Path:
    """Write the arm system as an SSP file.

    Parameters
    ----------
    system : dict
        :func:`cosim.arm_system.system_from_case`.
    fmus : dict
        ``{"arm_plant": path, "arm_controller": path}`` of the built FMUs.
    path : path-like
        The ``.ssp`` file to write (atomically).
    title : str
        Name of the system description.
    """
    from fmpy import read_model_description

    order = list(FMU_OF)
    mds = {n: read_model_description(str(fmus[FMU_OF[n]]), validate=False) for n in order}
    links = "\n".join(
        f'      <ssd:Connection startElement="{a}" startConnector="{ao}" endElement="{b}" '
        f'endConnector="{bi}"/>'
        for (a, ao), (b, bi) in system["connections"]
    )
    ssd = f'''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription {_NS} version="1.0" name={quoteattr(title)}>
  <ssd:System name="arm">
    <ssd:ParameterBindings>
      <ssd:ParameterBinding source="{PARAMETERS}"/>
    </ssd:ParameterBindings>
    <ssd:Elements>
{chr(10).join(_component(n, mds[n]) for n in order)}
    </ssd:Elements>
    <ssd:Connections>
{links}
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0.0" stopTime="{float(system["stop_time"])!r}"/>
</ssd:SystemStructureDescription>
'''
    values = {f"{n}.{k}": v for n in order for k, v in system["instances"][n].items()}
    plant = system["instances"]["plant"]
    for k in range(1, plant["n"] + 1):  # the controller's inputs at the start posture
        values[f"controller.q{k}"] = plant.get(f"q0[{k}]", 0.0)
        values[f"controller.qd{k}"] = plant.get(f"qd0[{k}]", 0.0)
    params = []
    for full, v in values.items():
        inst, var = full.split(".", 1)
        typ = next(x.type for x in mds[inst].modelVariables if x.name == var)
        if typ == "Boolean" and not v:
            continue
        params.append(f"    <ssv:Parameter name={quoteattr(full)}>{_value_xml(typ, v)}</ssv:Parameter>")
    ssv = f"""<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet {_NS} version="1.0" name="arm">
  <ssv:Parameters>
{chr(10).join(params)}
  </ssv:Parameters>
</ssv:ParameterSet>
"""
    path = Path(path)
    with atomic_path(path) as tmp:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("SystemStructure.ssd", ssd)
            z.writestr(PARAMETERS, ssv)
            for n in order:
                z.write(fmus[FMU_OF[n]], f"resources/{n}.fmu")
    return path
