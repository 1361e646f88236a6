"""``astrobaby export plant``: its arguments only (:mod:`astrobaby.plant.export` runs it)."""

from __future__ import annotations

from pathlib import Path

from astrobaby.cosim.commands import component_arguments, lazy

__all__ = ["add_export"]


def add_export(kinds) -> None:
    p = kinds.add_parser("plant", help="the Exudyn robot (parameters from a scenario or --param)")
    p.add_argument("scenario", type=Path, nargs="?", help="a scenario whose exudyn-robot component to export")
    component_arguments(p, "exudyn-robot", Path("fmus/build/AstroBabyPlant.fmu"))
    p.set_defaults(func=lazy("astrobaby.plant.export", "cmd_plant"))
