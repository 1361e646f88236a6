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
from .typical import TypicalActions

__all__ = ["Goal", "Plan", "Level"]


@dataclass(frozen=True)
class Goal:
    """A cost to minimize.

    Without features: ``|goal input − target|`` (the creator's goal).  With
    features (a passed goal, "make f = c"): ``Σ |f_i − c_i| / band_i``, each
    term in units of its own fuzzy band.
    """

    features: tuple[Feature, ...] = ()
    target: tuple[float, ...] | float = 0.0
    band: tuple[float, ...] = ()
    #: steps ahead the value is judged, extrapolated with its change over the lag
    #: (``decomposition.anticipation`` for a passed goal, ``decomposition.goal_anticipation`` for the creator's)
    anticipation: float = 0.0

    def with_target(self, target: tuple[float, ...]) -> Goal:
        """The same goal with another target (``dataclasses.replace``, made directly: a plan's refinement
        moves its sub-goals' targets most steps)."""
        return Goal(self.features, target, self.band, self.anticipation)

    def cost(self, percept: np.ndarray, context: np.ndarray, goal: float, goal_before: float | None = None) -> float:
        """The cost now, of the value ``anticipation`` lags ahead: v + h (v − v_before)."""
        h = self.anticipation
        if not self.features:
            before = goal if goal_before is None else goal_before
            return abs(goal + h * (goal - before) - self.target)
        total = 0.0
        for f, c, b in zip(self.features, self.target, self.band):
            v = f.value(percept, context)
            total += abs(v + h * (v - f.value(context, context)) - c) / b
        return total

    def met(self, percept: np.ndarray, context: np.ndarray, fraction: float = 1.0) -> bool:
        """Every |f − c| within ``fraction`` of its band (never, for the creator's goal)."""
        if not self.features:
            return False
        for f, c, b in zip(self.features, self.target, self.band):  # a loop, not all(): on the hot path
            if not abs(f.value(percept, context) - c) <= fraction * b:
                return False
        return True

    def describe(self) -> str:
        if not self.features:
            return f"minimize |goal - {self.target:.4g}|"
        return "make " + " and ".join(f"{f.name} = {c:.4g}" for f, c in zip(self.features, self.target))


@dataclass
class Plan:
    """ "IF <empty> ∧ goal THEN make f = c" with the action that serves the goal once f ≈ c.

    ``c`` and ``action`` are refined by averaging every time a good experience
    is met with every f within ``decomposition.met_fraction`` of its band (Sec. III:
    "this number is refined every time the same schema is encountered").
    """

    features: tuple[Feature, ...]
    c: np.ndarray
    band: np.ndarray
    action: np.ndarray
    n: int

    def values(self, percept: np.ndarray, context: np.ndarray) -> list[float]:
        """The features of one percept and context, in plain floats."""
        return [f.value(percept, context) for f in self.features]

    def met(self, percept: np.ndarray, context: np.ndarray, fraction: float = 1.0) -> bool:
        """Every |f − c| within ``fraction`` of its band (in plain floats: asked several times a step)."""
        for f, c, b in zip(self.features, self.c.tolist(), self.band.tolist()):
            if not abs(f.value(percept, context) - c) <= fraction * b:
                return False
        return True

    def refine(self, values, action) -> None:
        """``values`` of the features and ``action`` (sequences of numbers) averaged into c and the action,
        in place: in plain floats, the same IEEE operations as NumPy's on the arrays (asked most steps)."""
        self.n += 1
        n = self.n
        self.c[:] = [c + (v - c) / n for c, v in zip(self.c.tolist(), values)]
        self.action[:] = [
            a + (u - a) / n for a, u in zip(self.action.tolist(), np.asarray(action, dtype=float).tolist())
        ]

    def channels(self) -> tuple[int, ...]:
        """The percept channels the plan's features are made of."""
        return tuple(sorted({i for f in self.features for i in f.channels}))

    def subgoal(self, anticipation: float = 0.0) -> Goal:
        """The goal this plan passes to the next finer level: "make f = c"."""
        return Goal(self.features, tuple(float(c) for c in self.c), tuple(float(b) for b in self.band), anticipation)

    def subgoals(self, anticipation: float = 0.0, start: int = 0) -> list[Goal]:
        """The plan as a string of sub-goals, one per feature from ``start`` on: "make f_i = c_i"
        (``decomposition.mode`` ``string`` or ``parallel``)."""
        return [
            Goal((f,), (float(c),), (float(b),), anticipation)
            for f, c, b in list(zip(self.features, self.c, self.band))[start:]
        ]

    def describe(self) -> str:
        parts = [f"{f.name} = {c:.4g} (±{b:.3g})" for f, c, b in zip(self.features, self.c, self.band)]
        return "IF <empty> AND goal THEN make " + " and ".join(parts)


@dataclass(eq=False)
class Level:
    """One level of resolution: its goal, and either baby schemata (the actuator level) or a plan.

    A level is compared by identity (``eq=False``): two levels are never the same for having equal
    fields, and finding one in the chain (``chain.index(level)``, each step) compares no fields."""

    id: int
    goal: Goal
    created: int
    plan: Plan | None = None
    index: NestedIndex | None = None
    typical: TypicalActions | None = None
    schemata: list = field(default_factory=list)
    #: the schemata made or refined since the last snapshot, each once (the knowledge base rewrites those only)
    changed: list = field(default_factory=list)
    #: running scale of |Δgoodness| at this level, so that thresholds are dimensionless
    scale: float = 0.0
    #: experiences of this level's goal seen so far (the scale's warm-up)
    seen: int = 0
    #: the percept channels its situations are made of (None: all)
    channels: tuple[int, ...] | None = None
    #: its spatial resolution relative to the first level's (finer levels: > 1, ``perception.refine``
    #: times their parent's)
    fine: float = 1.0
    #: the actuator channels it commands (None: every channel it has a typical command for; set with
    #: ``attention.focus``); replaced by a new array when it changes, never changed in place
    commands: np.ndarray | None = None
    #: the actuator channels taken from it for good when a level made no progress
    #: (:mod:`~astrobaby.controller.progress`; None: none)
    excluded: np.ndarray | None = None
    #: per episode since its channels were last re-chosen (the last two windows): the fraction of its
    #: steps its goal was met
    record: list = field(default_factory=list)
    #: this episode's steps counted, and those with its goal met
    episode_steps: int = 0
    episode_met: int = 0
    #: per actuator channel, the sum over the recorded episodes of its relevance over that of its most
    #: relevant commanded channel, then the count of episodes summed (None: none yet)
    shares: list | None = None
    #: stage 3 (:mod:`~astrobaby.controller.damping`): the id of the bang-bang level in whose band this
    #: level acts (None: a level of stages 1 and 2)
    within: int | None = None
    #: ... and, of a bang-bang level, that stage-3 level (None: none formed)
    hold: Level | None = None
    #: of a sub-goal's level: its rule commands counted since the last judgement of its control, and
    #: those of them at a bound of the action set (``damping.decisions``)
    bangbang: list = field(default_factory=lambda: [0, 0])
