"""Experiences and goodness.

Sec. II-B(2)(b), eq. (2): "Experiences E_{k,i} formulated at the i-th level of
resolution for the k-th moment of time are interpreted as our memories about
actions a_i(t_{k,i}) we performed in response to a particular situation
s_i(t_{k,i}) and what was the result s_i(t_k) of these actions",
E_{k,i} = {[s_i(t_{k,i}), a_i(t_{k,i}), ρ_i → s_i(t_k)] g_{k,i}, ρ_i}, with
g_{k,i} "the increment of goodness achieved during the interval of time".

Sec. III: random commands give "a change in the environment and a change in
the goodness (change in the [cost] to goal divided by the step size)" (the paper's cost
is its robot's; here it is whatever the creator connects to ``goal``).

Here, for each level's goal with cost c (|goal − target|, or |f − c| for a
passed goal): the *goodness* of a step is the improvement of the cost per
step, g_t = c_{t−1} − c_t; the *Δgoodness* of an experience is its change,
g_t − g_{t−1} -- what the action added to the rate of improvement, so that an
action is credited with what it did rather than with the motion it inherited.
Δgoodness is expressed in units of its own running mean magnitude at that
level, so that the user's desired threshold (``abduction.desired``) is dimensionless.
"""

from __future__ import annotations

from collections import deque
from itertools import islice
from typing import NamedTuple

import numpy as np

__all__ = ["Experience", "Goodness", "Trials", "replay"]


class Experience(NamedTuple):
    """s(t−1) = (percept, context), the action taken, the result percept, Δgoodness per level.

    ``dgoodness`` is aligned with the learner's chain of levels (coarsest first,
    the actuator level last); ``acted`` is the schema or level whose rule chose
    the action (None for a random move).
    """

    percept: np.ndarray
    context: np.ndarray
    action: np.ndarray
    acted: object
    result: np.ndarray
    dgoodness: tuple[float, ...]


class Goodness:
    """Remembers the last step and turns the next one into an :class:`Experience`."""

    #: weight of the newest |Δgoodness| in the running scale of a level
    ALPHA = 0.01
    #: a |Δgoodness| beyond this many scales is a discontinuity of the percept (a wrapping
    #: channel, a dropout), not an effect of the action: no experience is made of it
    JUMP = 8.0
    WARMUP = 50

    def __init__(self) -> None:
        self.restart()

    def restart(self) -> None:
        """Forget the last step (a new episode, or a new set of levels)."""
        self._prev = None
        self._goal_before: float | None = None
        self._costs: list[float] | None = None
        self._rates: list[float] | None = None

    def remember(self, percept, context, action, acted) -> None:
        """What was seen and done this step, for the experience of the next.  The arrays are kept, not
        copied: the learner gives perception's own percepts and the step's new action, which nothing
        changes afterwards (and perception knows its own percepts again: their cells are not computed
        twice, :meth:`Perception.key`)."""
        self._prev = (percept, context, action, acted)

    def experience(self, chain, percept: np.ndarray, context: np.ndarray, goal: float) -> Experience | None:
        """The experience that ended with this percept (Δgoodness for each level of ``chain``), or None
        while there is none yet."""
        before = self._goal_before
        self._goal_before = goal
        costs = [lv.goal.cost(percept, context, goal, before) for lv in chain]
        prev, old_costs, old_rates = self._prev, self._costs, self._rates
        self._costs = costs
        if old_costs is None:
            return None
        rates = [a - b for a, b in zip(old_costs, costs)]
        self._rates = rates
        if old_rates is None or prev is None or prev[1] is None:
            return None
        dg = [self.judge(lv, r - r0) for lv, r, r0 in zip(chain, rates, old_rates)]
        # a discontinuity of the actuator level's goal (the finest of stages 1 and 2; stage 3's levels
        # come after it) drops the experience
        for d, lv in zip(reversed(dg), reversed(chain)):
            if lv.within is None:
                if d is None:
                    return None
                break
        p, k, a, acted = prev  # the result: perception's own array, as the percept before it
        return Experience(p, k, a, acted, percept, tuple([0.0 if d is None else d for d in dg]))

    @classmethod
    def judge(cls, level, d: float) -> float | None:
        """A change of goodness ``d`` in units of ``level``'s running scale (which it updates);
        None for a discontinuity."""
        if level.seen > cls.WARMUP and abs(d) > cls.JUMP * level.scale:
            return None
        level.seen += 1
        level.scale = abs(d) if level.scale == 0.0 else level.scale + cls.ALPHA * (abs(d) - level.scale)
        return d / level.scale if level.scale > 0 else 0.0


def replay(level, trials):
    """The remembered trials judged by ``level``'s goal, as if it had been there: for each step
    ``(percept, context, levels, random)`` of ``trials`` (the last ``attention.trials`` steps; None
    where an episode restarted), the same with the Δgoodness it earned for this goal (in the
    level's units, whose scale warms up).

    A new level's goal is judged over what the robot already did -- "by trial and error, the
    space robot learns the function of its actuators" (Sec. I) -- without redoing the trials.
    """
    prev = cost = rate = None
    for t in trials:
        if t is None:
            prev = cost = rate = None
            continue
        c = level.goal.cost(t[0], t[1], 0.0)
        if cost is not None:
            r = cost - c
            if rate is not None and prev is not None:
                dg = Goodness.judge(level, r - rate)
                if dg is not None:
                    yield (*prev, dg)
            rate = r
        cost, prev = c, t


class Trials:
    """The last ``attention.trials`` steps ``(percept, context, levels, random)`` -- None where an
    episode restarted -- which a new level's goal judges (:func:`replay`), numbered as they came
    (``made``: the last one's number), so that a knowledge base keeps them as they come."""

    def __init__(self, size: int):
        self.items: deque = deque(maxlen=size)
        self.made = 0

    def __iter__(self):
        return iter(self.items)

    def append(self, trial: tuple | None) -> None:
        self.items.append(trial)
        self.made += 1

    def since(self, number: int) -> list[tuple[int, tuple | None]]:
        """``(number, trial)`` of the trials kept that came after ``number``."""
        first = self.made - len(self.items) + 1
        skip = max(0, number - first + 1)
        return [(first + i, t) for i, t in enumerate(islice(self.items, skip, None), skip)]

    def load(self, rows: list[tuple[int, tuple | None]]) -> None:
        """The trials :meth:`since` gave, in order (a resumed learner's)."""
        self.items.clear()
        for _, t in rows[-self.items.maxlen :]:
            self.items.append(t)
        self.made = rows[-1][0] if rows else 0
