"""The controller taken out of a scenario, an ``external-input`` put in its place.

:func:`agent_interface` reads what the scenario's controller (a ``schema-learner`` or a
``random-policy``: the types that take :class:`~astrobaby.controller.parameters.LearnerParams`)
shows the system -- its inputs (``percept``, then ``goal``: the observation), its ``action``
output with its bounds and command levels, and the ``target`` of its goal -- through the learner's
own parameter model, so that the defaults are the learner's.  :func:`take_out` rewrites the
scenario's plain data (as its file holds it; not changed): the controller becomes an
``external-input`` of the same name, so every connection and the Gauss-Seidel order stay as they
are, and the episodes run without a count, without the controller among the notified and
without log columns (an environment writes no ``episodes.csv``).
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from astrobaby.cosim.errors import ParameterError, ScenarioError
from astrobaby.cosim.params import validate
from astrobaby.cosim.yamlsrc import Lines, where

__all__ = ["AgentInterface", "AGENT_TYPES", "agent_interface", "take_out"]

#: component types an environment can take out (their parameters are the learner's)
AGENT_TYPES = ("schema-learner", "random-policy")


@dataclass(frozen=True)
class AgentInterface:
    """What the controller ``name`` exchanged with the system.

    Attributes
    ----------
    name : str
        The component taken out (its name stays, as an ``external-input``).
    inputs : tuple of (str, int)
        Its inputs in observation order, with their sizes (0 for a scalar).
    goal : int
        Index of the goal percept in the flat observation (the ``goal`` input).
    target : float
        The value the goal is to be brought to: the cost is ``|goal - target|`` (goal's unit).
    grid : ndarray, shape (channels, levels)
        The command levels of each action channel, from ``action.low`` to ``action.high``.
    """

    name: str
    inputs: tuple[tuple[str, int], ...]
    goal: int
    target: float
    grid: np.ndarray

    @property
    def low(self) -> np.ndarray:
        """Lowest command of each action channel."""
        return self.grid[:, 0]

    @property
    def high(self) -> np.ndarray:
        """Highest command of each action channel."""
        return self.grid[:, -1]

    @property
    def observation_size(self) -> int:
        return sum(max(1, n) for _, n in self.inputs)

    def observation(self, values: list[Any]) -> np.ndarray:
        """The flat observation (float64) from the inputs' values, in :attr:`inputs` order."""
        return np.concatenate([np.atleast_1d(np.asarray(v, dtype=float)) for v in values])

    def cost(self, observation: np.ndarray) -> float:
        """``|goal - target|`` of an observation."""
        return abs(float(observation[self.goal]) - self.target)


def _error(lines: Lines, path: tuple, message: str) -> ScenarioError:
    return ScenarioError(where(lines, path, message))


def agent_interface(data: Mapping[str, Any], agent: str, lines: Lines) -> AgentInterface:
    """The interface of component ``agent`` of scenario ``data``; a :class:`ScenarioError` placed by ``lines``."""
    from astrobaby.controller.interface import action_grid, learner_variables
    from astrobaby.controller.parameters import LearnerParams

    components = data.get("components") if isinstance(data, Mapping) else None
    if not isinstance(components, Mapping) or agent not in components:
        known = ", ".join(components) if isinstance(components, Mapping) else "none"
        raise _error(lines, ("components",), f"no component called {agent!r} to take out (it has: {known})")
    if not data.get("episodes"):
        raise _error(lines, (), "an environment needs a scenario with an 'episodes:' block (resets and a reach)")
    comp = components[agent]
    at = ("components", agent)
    kind = comp.get("type") if isinstance(comp, Mapping) else None
    if kind not in AGENT_TYPES:
        raise _error(lines, at + ("type",), f"{kind!r} cannot be taken out: an agent replaces one of {AGENT_TYPES}")
    if comp.get("step_multiple", 1) != 1:
        raise _error(lines, at + ("step_multiple",), "an agent acts every step: step_multiple must be 1")
    try:
        params = validate(LearnerParams, comp.get("parameters") or {})
    except ParameterError as exc:
        raise _error(lines, at + ("parameters",) + exc.path, exc.message) from None
    inputs = tuple((v.name, v.shape[0] if v.shape else 0) for v in learner_variables(params) if v.causality == "input")
    names = [n for n, _ in inputs]
    goal = sum(max(1, n) for _, n in inputs[: names.index("goal")])
    return AgentInterface(agent, inputs, goal, float(params.target), action_grid(params))


def take_out(data: Mapping[str, Any], interface: AgentInterface, max_steps: int | None = None) -> dict[str, Any]:
    """Scenario ``data`` with the controller replaced by an ``external-input`` (see the module docstring).

    ``max_steps``: the episodes' length instead of the scenario's (None: the scenario's).
    """
    data = copy.deepcopy(dict(data))
    name = interface.name
    data["components"][name] = {
        "type": "external-input",
        "parameters": {"inputs": dict(interface.inputs), "outputs": {"action": int(interface.grid.shape[0])}},
    }
    data["record"] = []
    ep = dict(data["episodes"])
    ep["notify"] = [n for n in ep.get("notify") or [] if n != name]
    ep.pop("log", None)
    ep.pop("count", None)
    if max_steps is not None:
        ep["max_steps"] = max_steps
    data["episodes"] = ep
    return data
