"""Manipulators: the only writers besides the algorithm.

:class:`Episodes` runs the paper's protocol on one component: at the start of
each episode it draws the component's reset parameters (start pose, beacon
position, ...) from uniform ranges, resets it, and ends the episode when a
signal falls below a radius (reached) -- or its distance from a target does,
on ``hold`` consecutive steps -- or after ``max_steps`` steps.  Other
components are not touched: what the learner knows persists across episodes.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .algorithm import blame
from .execution import Execution, Manipulator
from .variables import VarRef

__all__ = ["Episodes", "EpisodeRecord", "ResetRange"]


@dataclass(frozen=True)
class ResetRange:
    """Uniform range of one reset parameter; ``low == high`` for a fixed value."""

    low: np.ndarray
    high: np.ndarray
    scalar: bool = False

    def draw(self, rng: np.random.Generator):
        v = rng.uniform(self.low, self.high)
        return float(v) if self.scalar else v


@dataclass(frozen=True)
class EpisodeRecord:
    """One finished episode."""

    episode: int
    start_step: int
    steps: int
    reached: bool
    start_value: float
    end_value: float
    start: dict
    log: dict


class Episodes(Manipulator):
    """Episode resets of ``component`` (see the module docstring).

    Parameters
    ----------
    component : str
        The component to reset (its ``set`` + ``reset(t)`` are called).
    ranges : mapping of str to ResetRange
        Parameter variables of ``component`` and how to draw them.
    reach : VarRef, optional
        The signal whose value below ``radius`` ends an episode as reached.
    radius : float
    target : float, optional
        With a target, the value compared with ``radius`` is ``|signal - target|``
        (a setpoint error); it is also the episode's start and end value.
    hold : int
        Consecutive steps (the start included) the value must stay below ``radius``.
    max_steps : int
        Steps after which an episode ends unreached.
    count : int, optional
        Number of episodes after which the run ends.
    seed : int
        Seed of the generator that draws the reset values.
    notify : list of str
        Components told of each new episode: ``set({"episode": k})`` after the reset.
    log : mapping of str to (VarRef, "start" | "end", bool)
        Extra columns: a signal's value at the episode's start or end,
        divided by the step size when the flag is set.
    """

    def __init__(
        self,
        component: str,
        ranges: Mapping[str, ResetRange],
        reach: VarRef | None,
        radius: float,
        max_steps: int,
        count: int | None,
        seed: int,
        notify: list[str] = (),
        log: Mapping[str, tuple] | None = None,
        target: float | None = None,
        hold: int = 1,
    ):
        self.component = component
        self.target = target
        self.hold = int(hold)
        self._inside = 0
        self.ranges = dict(ranges)
        self.reach = reach
        self.radius = float(radius)
        self.max_steps = int(max_steps)
        self.count = count
        self.rng = np.random.default_rng(seed)
        self.notify = list(notify)
        self.log = dict(log or {})
        self.finished: list[EpisodeRecord] = []
        self._log_start: dict = {}
        self._episode = 0
        self._start_step = 0
        self._start_value = float("nan")
        self._start: dict = {}

    def simulation_initialized(self, execution: Execution) -> None:
        self._begin(execution)

    def step_commencing(self, execution: Execution) -> None:
        steps = execution.n - self._start_step
        value = self._value(execution)
        self._inside = self._inside + 1 if self.reach is not None and value < self.radius else 0
        reached = self._inside >= self.hold
        if reached or steps >= self.max_steps:
            log = dict(self._log_start)
            log.update(self._sample(execution, "end"))
            self.finished.append(
                EpisodeRecord(
                    self._episode, self._start_step, steps, bool(reached), self._start_value, value, self._start, log
                )
            )
            self._episode += 1
            if not self.done(execution):
                self._begin(execution)

    def signals(self) -> list[VarRef]:
        """Everything this manipulator reads."""
        return ([self.reach] if self.reach is not None else []) + [ref for ref, _, _ in self.log.values()]

    def _sample(self, execution: Execution, at: str) -> dict:
        return {
            col: float(execution.value(ref)) / (execution.step_size if per_step else 1.0)
            for col, (ref, when, per_step) in self.log.items()
            if when == at
        }

    def done(self, execution: Execution) -> bool:
        return self.count is not None and len(self.finished) >= self.count

    def _value(self, execution: Execution) -> float:
        if self.reach is None:
            return float("nan")
        value = float(execution.value(self.reach))
        return value if self.target is None else abs(value - self.target)

    def _begin(self, execution: Execution) -> None:
        slave = execution.system.slaves[self.component]
        self._start = {name: r.draw(self.rng) for name, r in self.ranges.items()}
        with blame(self.component, "reset"):
            if self._start:
                slave.set(self._start)
            slave.reset(execution.time)
        for name in self.notify:
            with blame(name, "set"):
                execution.system.slaves[name].set({"episode": self._episode})
        execution.algorithm.exchange(execution.time)
        self._start_step = execution.n
        self._inside = 0
        self._start_value = self._value(execution)
        self._log_start = self._sample(execution, "start")
