"""What the learner shows the master: its variables, and the values each actuator channel can take.

Shared by the ``schema-learner`` and the ``random-policy`` (which has the learner's interface, so
that a scenario's learner becomes the random policy by its ``type:`` alone).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from astrobaby.cosim.slave import Variable

from .levels import Level
from .parameters import LearnerParams

__all__ = ["action_grid", "learner_outputs", "learner_variables"]


def action_grid(params: LearnerParams) -> np.ndarray:
    """The values each actuator channel's command can take, shape (channels, levels)."""
    m, a = params.action_size, params.action
    low = np.broadcast_to(np.asarray(a.low, dtype=float), (m,))
    high = np.broadcast_to(np.asarray(a.high, dtype=float), (m,))
    return np.linspace(low, high, a.levels).T


def learner_variables(params: LearnerParams) -> list[Variable]:
    """``percept``, ``goal`` and ``episode`` in; ``action`` and what the learner reports of itself out."""
    n, m = params.percept_size, params.action_size
    return [
        Variable("percept", "input", (n,), description="sensor channels (meaning unknown)"),
        Variable("goal", "input", (), description="the goal percept; cost |goal - target|"),
        Variable("episode", "parameter", (), type="integer", description="set at an episode start"),
        Variable("action", "output", (m,), description="actuator commands"),
        Variable("n_schemata", "output", (), description="schemata alive"),
        Variable("n_killed", "output", (), description="schemata killed so far"),
        Variable("n_levels", "output", (), description="levels of resolution"),
        Variable("acting_level", "output", (), description="the level whose rule acted (-1: random)"),
        Variable(
            "command_levels",
            "output",
            (m,),
            description="per action channel, the level whose rule or plan gave its command (-1: random)",
        ),
    ]


def learner_outputs(learner) -> dict[str, Callable[[], Any]]:
    """Each variable's value of a set-up ``schema-learner`` (its parts as made by this setup), by name:
    what its ``get`` gives the master (an array a new one each time)."""
    ab, d = learner.abduction, learner.decision
    acting = lambda a: float(-1 if a is None else a.id if isinstance(a, Level) else a.level)  # noqa: E731
    return {
        "action": lambda: learner.action.copy(),
        "n_schemata": lambda: float(ab.created - ab.killed),
        "n_killed": lambda: float(ab.killed),
        "n_levels": lambda: float(len(learner.chain.levels)),
        "acting_level": lambda: acting(d.acted),
        "command_levels": lambda: d.source,
        "percept": lambda: learner.percept.copy(),
        "goal": lambda: learner.goal_value,
    }
