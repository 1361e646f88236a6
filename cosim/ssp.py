"""SSP: run a System Structure and Parameterization file (``.ssp``) made elsewhere.

The SSD is read with fmpy's :mod:`fmpy.ssp.ssd` (components, connectors,
connections through sub-systems, parameter bindings with inline or ``.ssv``
parameter values).  It becomes an ordinary scenario: one ``fmu`` component
per SSP component (named by its path, ``Sub_Comp``), parameter values as
start values, connections traced back to the component that produces them.
Start and stop time come from the SSD's ``DefaultExperiment``, the step size
from ``SimulationInformation/FixedStepMaster`` -- each can be overridden.
"""

from __future__ import annotations

import re
import shutil
import tempfile
import zipfile
from pathlib import Path
from typing import Any

from lxml import etree

from .errors import ScenarioError
from .scenario import Scenario, scenario_from_data
from .yamlsrc import Lines

__all__ = ["load_ssp"]

_NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription"}


def _name(path: str) -> str:
    """A component name of ours from an SSP element path (``Sub.Comp`` -> ``Sub_Comp``)."""
    name = re.sub(r"[^\w\-]", "_", path)
    return name if re.match(r"[A-Za-z_]", name) else f"c_{name}"


def _value(p) -> Any:
    t, v = p.type, p.value
    if t == "Real":
        return float(v)
    if t in ("Integer", "Enumeration"):
        return int(v)
    if t == "Boolean":
        return str(v).strip().lower() in ("true", "1")
    return v


def _experiment(path: Path) -> tuple[float | None, float | None, float | None]:
    """``(start, stop, step)`` from the SSD XML (fmpy does not read them)."""
    with zipfile.ZipFile(path) as z:
        root = etree.fromstring(z.read("SystemStructure.ssd"))
    ex = root.find("ssd:DefaultExperiment", _NS)
    master = root.find("ssd:System/ssd:SimulationInformation/ssd:FixedStepMaster", _NS)

    def num(el, attr):
        return float(el.get(attr)) if el is not None and el.get(attr) is not None else None

    return num(ex, "startTime"), num(ex, "stopTime"), num(master, "stepSize")


def _trace(connections: list) -> list:
    """Connections from producing component connectors to consuming ones (through sub-systems)."""
    from fmpy.ssp.ssd import System

    back = {id(b): a for a, b in connections}
    out = []
    for a, b in connections:
        while isinstance(a.parent, System) and a.parent.parent is not None and id(a) in back:
            a = back[id(a)]
        if not isinstance(a.parent, System) and not isinstance(b.parent, System):
            out.append((a, b))
    return out


def _start_values(component, cpath: str) -> dict[str, Any]:
    """Parameter values bound to ``component`` or to a system around it.

    A binding's names are relative to the element that holds it: plain variable
    names on the component, ``Comp.var`` (``Sub.Comp.var``...) on a system.
    Outer bindings are applied first; the innermost win.
    """
    chain, element = [], component
    while element is not None:
        chain.append(element)
        element = getattr(element, "parent", None)
    start: dict[str, Any] = {}
    for element in reversed(chain):
        epath = _elem_path(element)
        rel = "" if element is component else (cpath[len(epath) + 1 :] if epath else cpath) + "."
        for binding in element.parameterBindings:
            for pset in binding.parameterValues:
                for p in pset.parameters:
                    name = p.name
                    if binding.prefix and name.startswith(binding.prefix):
                        name = name[len(binding.prefix) :]
                    if name.startswith(rel):
                        start[name[len(rel) :]] = _value(p)
    return start


def _elem_path(element) -> str:
    parts = []
    while getattr(element, "parent", None) is not None:
        parts.append(element.name)
        element = element.parent
    return ".".join(reversed(parts))


def load_ssp(path: str | Path, stop_time: float | None = None, step_size: float | None = None) -> Scenario:
    """A :class:`Scenario` for the ``.ssp`` at ``path``; its FMUs are extracted to a temp dir.

    The temp dir is removed by ``scenario.cleanup()``.
    """
    from fmpy.ssp.simulation import add_path
    from fmpy.ssp.ssd import find_components, get_connections, read_ssd

    path = Path(path)
    where = f"SSP {path}"
    if not path.is_file():
        raise ScenarioError(f"{where}: no such file")
    if not zipfile.is_zipfile(path):
        raise ScenarioError(f"{where}: not an SSP (not a zip file)")
    try:
        ssd = read_ssd(str(path))
        add_path(ssd.system)
        components = find_components(ssd.system)
        connections = _trace(get_connections(ssd.system))
        t0, t1, h = _experiment(path)
    except KeyError as exc:
        raise ScenarioError(f"{where}: invalid SystemStructure.ssd: {exc}") from None
    except Exception as exc:
        raise ScenarioError(f"{where}: invalid SystemStructure.ssd: {str(exc).splitlines()[0]}") from exc
    t0 = t0 or 0.0
    t1 = stop_time if stop_time is not None else (t1 if t1 is not None else t0 + 1.0)
    h = step_size if step_size is not None else (h if h is not None else (t1 - t0) / 500)
    unzipdir = Path(tempfile.mkdtemp(prefix="astrobaby-ssp-"))
    with zipfile.ZipFile(path) as z:
        z.extractall(unzipdir)
    names = {}
    data: dict[str, Any] = {
        "name": _name(ssd.name or path.stem),
        "step": h,
        "start_time": t0,
        "stop": {"time": t1 - t0},
        "components": {},
        "connections": [],
    }
    for c in components:
        cpath = _elem_path(c)
        names[id(c)] = n = _name(cpath)
        data["components"][n] = {
            "type": "fmu",
            "parameters": {"fmu": str(unzipdir / c.source), "start": _start_values(c, cpath)},
        }
    for a, b in connections:
        data["connections"].append(f"{names[id(b.parent)]}.{b.name} <- {names[id(a.parent)]}.{a.name}")
    try:
        scenario = scenario_from_data(data, Lines(str(path), {}), path)
    except BaseException:
        shutil.rmtree(unzipdir, ignore_errors=True)
        raise
    scenario.cleanup = lambda: shutil.rmtree(unzipdir, ignore_errors=True)
    return scenario
