"""``astrobaby export plant [SCENARIO.yaml] [--param NAME=VALUE ...] -o FMU``: the Exudyn robot
as an FMI 2.0 co-simulation FMU (through pythonfmu, see :mod:`astrobaby.cosim.export`).

The robot's parameters -- from the scenario's ``exudyn-robot`` component, or the
defaults, with ``--param`` on top -- are validated here and baked into the FMU;
its top-level numbers (``mass``, ``max_force``, ``substeps``, ``seed``, ...) are
FMU parameters, and so are the episode start values (``start_position[0]``, ...,
``beacon_position[2]``), with the scenario's values as start values.  Inputs
``thrust[j]`` and ``external_force[k]``; outputs every output of the robot,
element by element (``sensors[0]``, ``distance``, ``position[1]``, ...).  The
Exudyn model is built when the FMU is initialized; its state can be got, set
and serialized (bit-exact).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from astrobaby.cosim.errors import ParameterError
from astrobaby.cosim.export import ExportError, export_fmu, parse_params
from astrobaby.cosim.params import merged, validate

from .parameters import RobotParams
from .robot import START_NAMES

__all__ = ["cmd_plant", "export_plant", "robot_parameters"]

TYPE = "exudyn-robot"
DEFAULT_OUT = Path("fmus/build/AstroBabyPlant.fmu")


def cmd_plant(args: argparse.Namespace) -> int:
    params, where = robot_parameters(args.scenario, args.component, parse_params(args.param))
    out = export_plant(params, args.output, where)
    print(f"plant FMU from {where} -> {out}")
    return 0


def robot_parameters(scenario: Path | None, component: str | None, overrides: dict) -> tuple[RobotParams, str]:
    """The validated robot parameters and where they come from (for messages)."""
    from astrobaby.cosim.scenario import component_seed, load_scenario

    raw: dict = {}
    where = "defaults"
    sc = None
    if scenario is not None:
        sc = load_scenario(scenario)
        robots = [n for n, c in sc.spec.components.items() if c.type == TYPE]
        if component is not None:
            if component not in robots:
                raise ExportError(
                    f"{scenario}: no {TYPE} component called {component!r} (it has: {', '.join(robots) or 'none'})"
                )
            robots = [component]
        if not robots:
            raise ExportError(f"{scenario}: no component of type {TYPE} to export")
        if len(robots) > 1:
            raise ExportError(f"{scenario}: several {TYPE} components ({', '.join(robots)}); name one with --component")
        name = robots[0]
        raw = dict(sc.spec.components[name].parameters)
        raw.setdefault("seed", component_seed(sc.spec.seed, name))  # as the scenario would run it
        where = f"{scenario}: components.{name}"
    elif component is not None:
        raise ExportError("--component needs a scenario")
    raw = merged(raw, overrides)
    try:
        return validate(RobotParams, raw), where
    except ParameterError as exc:
        field = ".".join(map(str, exc.path))
        if exc.path and exc.path[0] in overrides:
            raise ExportError(f"--param {field}: {exc.message}") from None
        if sc is not None:  # the scenario's line
            raise sc.error(("components", name, "parameters") + exc.path, exc.message) from None
        raise ExportError(f"{where}: parameters.{field}: {exc.message}") from None


def export_plant(params: RobotParams, out: Path, where: str = "defaults") -> Path:
    """Write the robot with ``params`` as an FMU at ``out``."""
    starts = {k: list(getattr(params, k)) for k in START_NAMES[:-1]}
    starts["beacon_position"] = list(params.beacon.position)
    return export_fmu(
        out,
        "AstroBabyPlant",
        TYPE,
        params.model_dump(mode="json", exclude_none=True),
        where=where,
        description="Astro-baby thruster robot (Exudyn rigid body, astrobaby plant/)",
        starts=starts,
        can_get_state=True,
    )
