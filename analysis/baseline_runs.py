"""The baselines run through the run's own scenario, the learner swapped out.

The scenario is read again, the learner (and every connection to or from it)
removed, a baseline of :mod:`astrobaby.analysis.baselines` put in its place in the
Gauss-Seidel order (so it sees the plant's outputs exactly as the learner
did), connected to the robot's angles, angular velocity and thrust, and run
for a small number of episodes with the run's seed -- so the episodes start
from the same poses and beacons as the learner's first episodes.  Each
baseline's results go to ``DIR/baselines/<law>/`` like any run's.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import yaml

from astrobaby.cosim.run import run_scenario
from astrobaby.cosim.scenario import scenario_from_text

from . import baselines  # noqa: F401  (registers the baseline types even before the entry points are installed)
from .attitude import Plant
from .runs import Run, read_csv

__all__ = ["LAWS", "baseline_scenario_data", "run_baselines"]

#: law name -> component type
LAWS = {"time-optimal": "time-optimal-baseline", "lqr": "lqr-baseline"}


def _mentions(text: str, component: str) -> bool:
    return any(part.strip().split(".")[0].split("[")[0] == component for part in text.split("<-"))


def baseline_scenario_data(
    data: dict[str, Any], step: float, plant: Plant, law: str, episodes: int | None, learner: str | None
) -> dict[str, Any]:
    """Scenario ``data`` (plain data, as its file holds it; not changed) with ``learner`` replaced by
    the ``law`` baseline, for ``episodes`` episodes (None: the scenario's own stop and count)."""
    data = copy.deepcopy(data)
    name = "baseline"
    comps = {k: v for k, v in data["components"].items() if k != learner}
    comps[name] = {
        "type": LAWS[law],
        "parameters": {
            "alpha_max": [a.alpha_max for a in plant.axes],
            "bound": [a.bound for a in plant.axes],
            "step": step,
        },
    }
    connections = [
        c
        for c in data.get("connections", [])
        if not (learner and _mentions(c, learner)) and not c.strip().startswith(f"{plant.name}.thrust")
    ]
    r = plant.name
    for i, a in enumerate(plant.axes):
        connections += [
            f"{name}.error[{i}] <- {r}.angles[{a.angle}]",
            f"{name}.angular_velocity[{i}] <- {r}.angular_velocity[{a.body_axis}]",
            f"{r}.thrust[{a.channel}] <- {name}.torque[{i}]",
        ]
    if plant.main is not None:
        connections.append(f"{r}.thrust[{plant.main}] <- {name}.main")
    data.update(
        name=f"{data['name']}-{law}",
        components=comps,
        connections=connections,
        record=[f"{r}.distance", f"{r}.angles", f"{r}.thrust"],
        record_interval=1,
    )
    data.pop("channel_permutation", None)
    if data.get("order"):
        data["order"] = [name if c == learner else c for c in data["order"] if c in comps or c == learner]
        if name not in data["order"]:
            data["order"].insert(0, name)
    ep = dict(data["episodes"])
    ep["notify"] = [n for n in ep.get("notify", []) if n in comps]
    ep["log"] = {
        k: v
        for k, v in ep.get("log", {}).items()
        if not (learner and _mentions(v["signal"] if isinstance(v, dict) else v, learner))
    }
    if episodes is not None:
        ep["count"] = episodes
        data["stop"] = {"steps": episodes * int(ep["max_steps"]) + 1}
    data["episodes"] = ep
    return data


def run_baselines(
    run: Run, plant: Plant, episodes: int, learner: str | None, progress: bool = True
) -> dict[str, dict[str, Any]]:
    """Run every law of :data:`LAWS`; per law its ``episodes.csv`` columns and its folder."""
    out = {}
    for law in LAWS:
        text = Path(run.scenario.path).read_text(encoding="utf-8")
        data = baseline_scenario_data(yaml.safe_load(text), run.step, plant, law, episodes, learner)
        scenario = scenario_from_text(yaml.safe_dump(data, sort_keys=False), f"{run.scenario.path} ({law} baseline)")
        folder = run.path / "baselines" / law
        run_scenario(scenario, folder, seed=run.summary.get("seed"), progress=progress)
        out[law] = {"episodes": read_csv(folder / "episodes.csv"), "folder": folder}
    return out
