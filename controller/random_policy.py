"""The ``random-policy`` component type: the learner's bootstrap alone, the baseline every learning
figure is compared with.

It takes a ``schema-learner``'s parameters unchanged (so that a scenario's learner becomes the random
policy by its ``type:`` alone, keeping its name, connections and seed) and uses only those of the
bootstrap: the action grid (``action_size``, ``action``) and the random signal
(``bootstrap.explore``, ``bootstrap.hold``, ``seed``).  Every step it gives the random signal
(:class:`~astrobaby.controller.decision.RandomSignal`, Sec. III: "IF <no rule for this situation>
THEN <give random signal to actuators>"), drawn anew at each episode start -- exactly what a
learner that never ends its calibration gives.  It learns nothing and keeps no knowledge base; its
outputs are the learner's, with no schema and no level (``acting_level`` and ``command_levels`` -1).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from astrobaby.cosim.params import validate
from astrobaby.cosim.registry import register
from astrobaby.cosim.slave import Slave, StepStatus, Variable

from .decision import RandomSignal
from .interface import action_grid, learner_variables
from .parameters import LearnerParams

__all__ = ["RandomPolicy", "USES", "bootstrap_parameters", "random_policy"]

#: the learner parameters the random policy reads, besides the bootstrap's (the others are accepted and ignored)
USES = ("percept_size", "action_size", "action", "seed")


def bootstrap_parameters(parameters: Mapping[str, Any]) -> dict[str, Any]:
    """A learner's ``parameters`` cut to what its random policy reads: :data:`USES` and the
    bootstrap's ``explore`` and ``hold`` as the learner has them (its preset resolved), so that
    learners that differ elsewhere share one random baseline."""
    bootstrap = validate(LearnerParams, parameters).bootstrap
    out = {k: v for k, v in parameters.items() if k in USES}
    return {**out, "bootstrap": {"explore": bootstrap.explore, "hold": bootstrap.hold}}


class RandomPolicy(Slave):
    """The bootstrap's random signal to the actuators, every step.  See the module docstring."""

    def __init__(self, name: str, params: LearnerParams):
        self.name = name
        self.p = params
        self.grid = action_grid(params)  # as the learner's
        self._vars = learner_variables(params)

    def variables(self) -> Sequence[Variable]:
        return self._vars

    def setup(self, start_time: float) -> None:
        p = self.p
        self.signal = RandomSignal(self.grid, np.random.default_rng(p.seed), p.bootstrap.explore, p.bootstrap.hold)
        self.action = self.grid[:, self.grid.shape[1] // 2].copy()

    def set(self, values: Mapping[str, Any]) -> None:
        for k in values:
            if k == "episode":
                self.signal.restart()
            elif k not in ("percept", "goal"):
                raise KeyError(f"{self.name}: no input or parameter called {k!r}")

    def step(self, t: float, dt: float) -> StepStatus:
        self.action = self.signal()
        return StepStatus.OK

    def get(self, names: Sequence[str]) -> list[Any]:
        m = self.grid.shape[0]
        values = {
            "action": self.action,
            "n_schemata": 0.0,
            "n_killed": 0.0,
            "n_levels": 0.0,
            "acting_level": -1.0,
            "command_levels": np.full(m, -1.0),
        }
        try:
            return [np.array(values[n], copy=True) if n in ("action", "command_levels") else values[n] for n in names]
        except KeyError as exc:
            raise KeyError(f"{self.name}: no variable {exc.args[0]!r}") from None

    def reset(self, start_time: float) -> None:
        self.setup(start_time)

    def summary(self) -> dict[str, Any]:
        return {"schemata": 0.0, "killed": 0, "policy": "random"}


@register("random-policy", seeded=True, permute=("percept", "action"))
def random_policy(name: str, parameters: Mapping[str, Any]) -> RandomPolicy:
    """Factory of the ``random-policy`` component type (a ``schema-learner``'s parameters)."""
    return RandomPolicy(name, validate(LearnerParams, parameters))
