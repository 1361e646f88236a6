"""What the learner shows the master: its variables, and the values each actuator channel can take
(and which of them a command is).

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

__all__ = ["CommandLevels", "action_grid", "command_levels", "learner_outputs", "learner_variables"]


def action_grid(params: LearnerParams) -> np.ndarray:
    """The values each actuator channel's command can take, shape (channels, levels)."""
    m, a = params.action_size, params.action
    low = np.broadcast_to(np.asarray(a.low, dtype=float), (m,))
    high = np.broadcast_to(np.asarray(a.high, dtype=float), (m,))
    return np.linspace(low, high, a.levels).T


def command_levels(grid: np.ndarray, action: np.ndarray) -> np.ndarray:
    """The column of ``grid`` (``(channels, levels)``) nearest each channel's command in ``action``."""
    return np.abs(grid - action[:, None]).argmin(axis=1)


class CommandLevels:
    """:func:`command_levels` of one grid as a list, by a look-up where every command is one of the
    grid's values (as the decision's are; the nearest column is then the one equal to it), else the
    nearest column."""

    def __init__(self, grid: np.ndarray):
        self.grid = grid
        self._column = [{v: i for i, v in reversed(list(enumerate(row)))} for row in grid.tolist()]

    def __call__(self, action: np.ndarray) -> list[int]:
        out = []
        for column, a in zip(self._column, action.tolist()):
            c = column.get(a)
            if c is None:  # between the grid's values: the nearest
                return command_levels(self.grid, action).tolist()
            out.append(c)
        return out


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
