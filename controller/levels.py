"""Levels of resolution, their goals, and goal passing (task decomposition).

Sec. II-B(2)(c), *Task decomposition*: "actions of a lower resolution level
can be decomposed into sub-tasks that are goals for higher levels of
resolution".  Sec. III: when generalization finds f ≈ c, "a new low
resolution schema ... if <empty> and goal_1 are required then make sensor_n =
0" is created; "our goal ... is passed to the lower resolution level. And this
lower resolution level passes to the higher resolution level 'make sensor_n =
0'. The higher resolution level does not know how to do this, so it starts
again to give random commands collecting them in baby schemata. But these Baby
Schemata are judged with the new cost function."

The chain of levels, coarsest first, ends in the actuator level (the highest
resolution, which alone collects baby schemata).  Every coarser level holds a
:class:`Plan` -- its generalized schema "IF <empty> ∧ goal THEN make f = c"
plus the equal-weight mean action of the good schemata that had f ≈ c -- and
the goal it serves.  Deciding descends the chain: a level whose sub-goal is
met (|f − c| ≤ band) acts with its plan's action; otherwise the sub-goal is
the next finer level's business, down to the actuator level.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .generalization import Feature
from .situations import NestedIndex

__all__ = ["Goal", "Plan", "Level"]


@dataclass(frozen=True)
class Goal:
    """A cost to minimize: ``|goal input − target|`` (the creator's), or ``|f(percept) − c|``.

    ``feature`` None means the creator's goal percept (the ``goal`` input).
    """

    feature: Feature | None = None
    target: float = 0.0

    def cost(self, percept: np.ndarray, context: np.ndarray, goal: float) -> float:
        value = goal if self.feature is None else self.feature.value(percept, context)
        return abs(value - self.target)

    def describe(self) -> str:
        what = "goal" if self.feature is None else self.feature.name
        return f"minimize |{what} - {self.target:.4g}|"


@dataclass
class Plan:
    """"IF <empty> ∧ goal THEN make f = c" with the action that serves the goal once f ≈ c.

    ``c`` and ``action`` are refined by averaging every time a good experience
    is met with f inside the band (Sec. III: "this number is refined every time
    the same schema is encountered").
    """

    feature: Feature
    c: float
    band: float
    action: np.ndarray
    n: int

    def met(self, percept: np.ndarray, context: np.ndarray) -> bool:
        return abs(self.feature.value(percept, context) - self.c) <= self.band

    def refine(self, f: float, action: np.ndarray) -> None:
        self.n += 1
        self.c += (f - self.c) / self.n
        self.action += (action - self.action) / self.n

    def describe(self) -> str:
        return f"IF <empty> AND goal THEN make {self.feature.name} = {self.c:.4g} (±{self.band:.3g})"


@dataclass
class Level:
    """One level of resolution: its goal, and either baby schemata (the actuator level) or a plan."""

    id: int
    goal: Goal
    created: int
    plan: Plan | None = None
    index: NestedIndex | None = None
    schemata: list = field(default_factory=list)
    #: running scale of |Δgoodness| at this level, so that thresholds are dimensionless
    scale: float = 0.0
