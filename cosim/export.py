"""``astrobaby export ...``: components as FMI 2.0 co-simulation FMUs (through pythonfmu).

:func:`export_fmu` writes an FMU whose model class is :class:`astrobaby.cosim.pyfmu.SlaveFmu`:
the component type and its parameters go into the FMU's resources
(``astrobaby_component.json``), together with the files the component keeps
(a learner's knowledge base).  pythonfmu leaves ``ModelStructure/InitialUnknowns``
out of the model description and declares every output as depending on every
input; :func:`fix_model_structure` writes both from the slave's variables, so that
``fmpy.validation.validate_fmu`` finds no problem.

The ``export`` command (:func:`astrobaby.cosim.commands.add_export`) takes its kinds
from the ``astrobaby.exports`` entry points (``plant``: :mod:`astrobaby.plant.export`,
``controller``: :mod:`astrobaby.controller.export`), so ``cosim`` knows nothing of either.
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
import zipfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

from . import registry
from .errors import AstrobabyError, ParameterError, ScenarioError
from .params import merged
from .pyfmu import CONFIG
from .yamlsrc import loads

__all__ = ["export_fmu", "fix_model_structure", "installed_builder", "parse_params", "ExportError"]

#: the FMU's entry module: pythonfmu's loader looks for the text "class X(Fmi2Slave):"
ENTRY = '''"""Entry module of an astrobaby FMU; the model class is astrobaby.cosim.pyfmu.SlaveFmu."""
from astrobaby.cosim import pyfmu
from astrobaby.cosim.pyfmu import SlaveFmu as Fmi2Slave  # pythonfmu finds "class <name>(Fmi2Slave):" by its text

pyfmu.hold(globals())   # pythonfmu 0.7.0 drops a reference to these globals per instance


class AstroBabyFmu(Fmi2Slave):
    """A component of astrobaby as an FMU (what it is: resources/astrobaby_component.json)."""
'''


class ExportError(AstrobabyError, ValueError):
    """An FMU that cannot be exported from what was given."""


def parse_params(items: Sequence[str]) -> dict[str, Any]:
    """``["mass=12", "inertia=[1, 2, 2]"]`` -> ``{"mass": 12, "inertia": [1, 2, 2]}`` (values as YAML);
    a dotted name sets a field of a nested model: ``perception.bins=2`` -> ``{"perception": {"bins": 2}}``."""
    out: dict[str, Any] = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or not name.strip():
            raise ExportError(f"--param {item!r}: give NAME=VALUE")
        try:
            value = loads(text, "--param")[0]  # as in a scenario file: 1e-4 is a float
        except ScenarioError as exc:
            raise ExportError(f"--param {item!r}: the value is not YAML ({str(exc).partition(': ')[2]})") from None
        *groups, last = [part.strip() for part in name.split(".")]
        if not all(groups) or not last:
            raise ExportError(f"--param {item!r}: give NAME=VALUE, NAME a field or group.field")
        for group in reversed(groups):
            value, last = {last: value}, group
        out = merged(out, {last: value})
    return out


def installed_builder():
    """pythonfmu's ``FmuBuilder``, refused (:class:`ExportError`) when the ``pythonfmu`` imported in
    this process is not the installed one: a pythonfmu FMU loaded in this process by other means
    than astrobaby's master (which imports the installed pythonfmu first) imports the copy in its
    resources, which has no binaries, and a builder from it writes FMUs without any."""
    from importlib import metadata

    from pythonfmu import FmuBuilder

    home = Path(metadata.distribution("pythonfmu").locate_file("pythonfmu")).resolve()
    loaded = Path(sys.modules["pythonfmu"].__file__).resolve().parent
    if loaded != home:
        raise ExportError(
            f"pythonfmu was imported from {loaded}, not from its installation {home} (an FMU run in "
            "this process loaded its own copy): export in a fresh process"
        )
    return FmuBuilder


def export_fmu(
    out: Path,
    model_name: str,
    component_type: str,
    parameters: Mapping[str, Any],
    *,
    where: str,
    description: str = "",
    starts: Mapping[str, Any] | None = None,
    tunable: Sequence[str] = (),
    run_files: Mapping[str, Path] | None = None,
    can_get_state: bool = False,
) -> Path:
    """Write the component ``component_type`` with ``parameters`` as an FMU at ``out``.

    Parameters
    ----------
    where : str
        Where the parameters come from, for error messages (``scenarios/x.yaml: components.robot``).
    starts : mapping, optional
        Start values of the slave's parameter variables (vectors as lists).
    tunable : sequence of str
        Parameter variables that take effect when set in step mode (the others are ``fixed``).
    run_files : mapping of str to Path, optional
        Files the component reads from its folder (``{file name: path}``, e.g. a
        learner's knowledge base); the FMU copies them into its working folder at
        initialization and makes the component with ``run_dir`` and ``resume`` both
        that folder (it continues from them in place).
    can_get_state : bool
        The slave implements ``get_state`` / ``set_state``.
    """
    FmuBuilder = installed_builder()
    parameters = dict(parameters)
    slave = _probe(model_name, component_type, parameters, where)
    config = {
        "model_name": model_name,
        "description": description,
        "type": component_type,
        "parameters": parameters,
        "starts": {k: _plain(v) for k, v in (starts or {}).items()},
        "tunable": list(tunable),
        "run_files": sorted(run_files) if run_files is not None else None,
    }
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="astrobaby-export-") as tmp:
        tmp = Path(tmp)
        script = tmp / "astrobaby_fmu.py"
        script.write_text(ENTRY, encoding="utf-8")
        files = [tmp / CONFIG]
        files[0].write_text(json.dumps(config, indent=1), encoding="utf-8")
        for name, path in (run_files or {}).items():
            shutil.copyfile(path, tmp / name)
            files.append(tmp / name)
        path_before = list(sys.path)
        try:
            built = FmuBuilder.build_FMU(
                script,
                dest=out,
                project_files=files,
                canGetAndSetFMUstate=can_get_state,
                canSerializeFMUstate=can_get_state,
            )
        finally:
            sys.path[:] = path_before  # the builder leaves its temporary folder on sys.path
    feedthrough = {v.name for v in slave.variables() if v.causality == "output" and v.direct_feedthrough}
    fix_model_structure(Path(built), feedthrough)
    return Path(built)


def _probe(model_name: str, component_type: str, parameters: dict, where: str):
    """The component made once here, so bad parameters fail with one line before anything is built."""
    try:
        return registry.factory(component_type)(model_name, parameters)
    except ParameterError as exc:
        field = ".".join(str(p) for p in exc.path)
        raise ExportError(f"{where}: parameters{'.' + field if field else ''}: {exc.message}") from None
    except ScenarioError as exc:
        raise ExportError(f"{where}: {exc}") from None


def _plain(value):
    return value.tolist() if hasattr(value, "tolist") else value


def fix_model_structure(fmu: Path, feedthrough: set[str] = frozenset()) -> None:
    """Complete ``ModelStructure`` in ``fmu``'s model description (rewritten in place).

    ``Outputs``: an output whose slave variable is not ``direct_feedthrough``
    depends on no input (``dependencies=""``); ``InitialUnknowns``: every output
    (they are ``initial="calculated"``), as FMI 2.0 requires.
    """
    with zipfile.ZipFile(fmu) as z:
        entries = {info: z.read(info.filename) for info in z.infolist()}
    md_info = next(i for i in entries if i.filename == "modelDescription.xml")
    root = ET.fromstring(entries[md_info])
    variables = root.find("ModelVariables").findall("ScalarVariable")
    outputs = [(i + 1, v) for i, v in enumerate(variables) if v.get("causality") == "output"]
    structure = root.find("ModelStructure")
    for child in list(structure):
        structure.remove(child)
    if outputs:
        node = ET.SubElement(structure, "Outputs")
        for index, v in outputs:
            base = v.get("name").split("[")[0]
            attrib = {"index": str(index)}
            if base not in feedthrough:
                attrib["dependencies"] = ""
            ET.SubElement(node, "Unknown", attrib)
        initial = ET.SubElement(structure, "InitialUnknowns")
        for index, _ in outputs:
            ET.SubElement(initial, "Unknown", {"index": str(index)})
    ET.indent(root)
    entries[md_info] = ET.tostring(root, encoding="UTF-8", xml_declaration=True)
    tmp = fmu.with_suffix(".fmu.tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for info, data in entries.items():
            z.writestr(info, data)
    tmp.replace(fmu)
