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
level, so that the user's desired threshold is dimensionless.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Experience", "Goodness"]


@dataclass(frozen=True)
class Experience:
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

    def remember(self, learner, percept, context, action, acted) -> None:
        """What was seen and done this step, for the experience of the next."""
        self._prev = (percept.copy(), None if context is None else context.copy(), action.copy(), acted)

    def experience(self, learner, percept: np.ndarray, context: np.ndarray, goal: float) -> Experience | None:
        """The experience that ended with this percept, or None while there is none yet."""
        before = self._goal_before
        self._goal_before = goal
        costs = [lv.goal.cost(percept, context, goal, before) for lv in learner.chain]
        prev, old_costs, old_rates = self._prev, self._costs, self._rates
        self._costs = costs
        if old_costs is None:
            return None
        rates = [a - b for a, b in zip(old_costs, costs)]
        self._rates = rates
        if old_rates is None or prev is None or prev[1] is None:
            return None
        dg = []
        for lv, r, r0 in zip(learner.chain, rates, old_rates):
            d = r - r0
            if lv.seen > self.WARMUP and abs(d) > self.JUMP * lv.scale:
                dg.append(None)
                continue
            lv.seen += 1
            lv.scale = abs(d) if lv.scale == 0.0 else lv.scale + self.ALPHA * (abs(d) - lv.scale)
            dg.append(d / lv.scale if lv.scale > 0 else 0.0)
        if dg[-1] is None:
            return None
        p, k, a, acted = prev
        return Experience(p, k, a, acted, percept.copy(), tuple(0.0 if d is None else d for d in dg))
