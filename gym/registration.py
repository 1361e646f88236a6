"""The registered environments: ``astrobaby/<Name>-v0``, each a scenario of the repository's ``scenarios/``.

Gymnasium 1.x loads no plugins of its own accord (its ``gymnasium.envs`` entry points went with
``gym``), so the ids exist once :mod:`astrobaby.gym` is imported -- ``import astrobaby.gym``, or
``gymnasium.make("astrobaby.gym:astrobaby/Beacon-v0")``, which imports it.

The scenario files are not installed with the package (they are the repository's): a registered
id finds its file in the checkout the package was installed from (``pip install -e .``: this
module's folder is the checkout's ``gym/``, next to ``scenarios/``), and ``scenario=PATH`` --
a copy of the file anywhere, with the FMU paths it names -- always works instead::

    gymnasium.make("astrobaby/ThrusterFMU-v0", scenario="my/thruster_fmu2.yaml")

A version changes when an id's defaults change (Gymnasium's rule).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium

from astrobaby.cosim.errors import ScenarioError

from .env import ScenarioEnv

__all__ = ["ENVIRONMENTS", "SCENARIOS", "register_environments", "shipped", "shipped_scenario"]

#: the checkout's scenarios/ (exists for an editable install, or when run from a checkout)
SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"

#: id -> scenario file in scenarios/
ENVIRONMENTS = {
    "astrobaby/Beacon-v0": "beacon.yaml",
    "astrobaby/BeaconPlanar-v0": "beacon_planar.yaml",
    "astrobaby/ThrusterFMU-v0": "thruster_fmu2.yaml",
    "astrobaby/Oscillator-v0": "oscillator.yaml",
}


def shipped_scenario(file: str) -> Path:
    """The path of ``scenarios/<file>`` in the checkout; a one-line :class:`ScenarioError` when there is none."""
    path = SCENARIOS / file
    if not path.is_file():
        raise ScenarioError(
            f"scenarios/{file} is not next to this installation of astrobaby ({SCENARIOS} does not hold it: the "
            f"scenario files are the repository's, not installed); pass scenario=PATH to gymnasium.make"
        )
    return path


def shipped(file: str, scenario: str | Path | None = None, **options: Any) -> ScenarioEnv:
    """A registered environment: :class:`ScenarioEnv` of ``scenarios/<file>``, or of ``scenario`` when given."""
    return ScenarioEnv(shipped_scenario(file) if scenario is None else scenario, **options)


shipped.metadata = ScenarioEnv.metadata  # what gymnasium.make reads of an entry point to check render_mode


def register_environments() -> None:
    """Register every id of :data:`ENVIRONMENTS` (again: no change)."""
    for env_id, file in ENVIRONMENTS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point="astrobaby.gym.registration:shipped", kwargs={"file": file})
