"""Manipulators: the only writers besides the algorithm.

:class:`Episodes` runs the paper's protocol on one component: at the start of
each episode it draws the component's reset parameters (start pose, beacon
position, ...) from uniform ranges, resets it, and ends the episode when a
signal falls below a radius (reached) -- or its distance from a target does,
on ``hold`` consecutive steps -- or after ``max_steps`` steps.  Other
components are not touched: what the learner knows persists across episodes.
The ranges are drawn from one generator in the order the scenario lists them, so
the same ranges listed in another order give other episodes.

A run that continues an earlier one continues its episodes: :meth:`Episodes.run_state`
gives the number of the next episode, the generator's state and the last finished
episode (records out), :meth:`Episodes.continue_run` takes them back (records in).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass
from typing import Any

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

    def record(self) -> dict[str, Any]:
        """As JSON-able data (vectors as lists)."""
        out = asdict(self)
        out["start"] = {k: np.asarray(v).tolist() for k, v in self.start.items()}
        return out

    @classmethod
    def from_record(cls, data: Mapping[str, Any]) -> EpisodeRecord:
        """Back from :meth:`record`."""
        return cls(**{**data, "start": {k: np.asarray(v, dtype=float) for k, v in data["start"].items()}})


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

    Attributes
    ----------
    boundaries : list of callable
        ``f(execution)``, called in order when an episode has finished and before the next
        begins (the master saves what a run continues from there, and writes the episode's row).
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
        self._running = False  # an episode is in progress
        self.boundaries: list[Callable[[Execution], None]] = []

    def simulation_initialized(self, execution: Execution) -> None:
        self._begin(execution)

    def step_commencing(self, execution: Execution) -> None:
        ended = self._ended(execution)
        if ended is not None:
            self.finished.append(ended)
            self._episode += 1
            self._running = False
            for boundary in self.boundaries:
                boundary(execution)
            if not self.done(execution):
                self._begin(execution)

    def _ended(self, execution: Execution) -> EpisodeRecord | None:
        """The episode in progress as it ends at this step, or None while it goes on."""
        steps = execution.n - self._start_step
        value = self._value(execution)
        self._inside = self._inside + 1 if self.reach is not None and value < self.radius else 0
        reached = self._inside >= self.hold
        if not (reached or steps >= self.max_steps):
            return None
        log = dict(self._log_start)
        log.update(self._sample(execution, "end"))
        return EpisodeRecord(
            self._episode, self._start_step, steps, bool(reached), self._start_value, value, self._start, log
        )

    def run_state(self, execution: Execution, ending: bool) -> dict[str, Any]:
        """What a run continued from this step needs (records out): ``episode``, the number of the
        next episode; ``rng``, the state of the generator that draws its start; ``last``, the
        last finished episode (None before the first).

        ``ending``: the run ends here.  An episode that is over at this step (the run was cut at
        its end, before the step that would have recorded it) counts as finished, as it would
        have at the next step: it is ``last``, and the next episode is the one after it.  One
        that is not over is lost: the next episode takes its number.
        """
        last = self.finished[-1] if self.finished else None
        episode = self._episode
        if ending and self._running:
            ended = self._ended(execution)
            if ended is not None:
                last, episode = ended, episode + 1
        return {
            "episode": episode,
            "rng": self.rng.bit_generator.state,
            "last": None if last is None else last.record(),
        }

    def continue_run(self, state: Mapping[str, Any], carry: bool) -> None:
        """Continue from :meth:`run_state`'s ``state`` (records in), before the first episode begins;
        ``carry``: ``last`` is finished here too (the run continued never wrote it)."""
        self._episode = int(state["episode"])
        self.rng.bit_generator.state = state["rng"]
        if carry and state["last"] is not None:
            self.finished.append(EpisodeRecord.from_record(state["last"]))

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
        return self.count is not None and self._episode >= self.count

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
        self._running = True
        self._start_step = execution.n
        self._inside = 0
        self._start_value = self._value(execution)
        self._log_start = self._sample(execution, "start")
