"""The plan judged: a plan whose pursuit does not improve the creator's goal is dropped (the paper's case 1).

Sec. III, case 1 (generalization allowed from the first random moves): "although the performance of
the submarine improves, in some trials it has to perform several new random movements to be able to
generalize rules that it does not have."  A plan found from few baby schemata can hold a feature at
a value that does not serve the creator's goal, and the finer levels then learn to pursue it.

The learner keeps the paper's own learning-curve value of each episode: the creator's cost
``|goal − target|`` at the episode's first step over the episode's steps.  A plan is judged once,
``generalization.judge_after`` episodes after it was made: over the last ``generalization.judge_window``
of them, against the episodes without a plan so far (the random moves; none yet: the first window
after the plan).  At most ``generalization.judge_margin`` above is no improvement: the plan is
dropped -- the finer levels and their schemata go, the creator's level collects baby schemata
again, and the next generalization waits for twice as many of them.
"""

from __future__ import annotations

from .events import Events
from .parameters import GeneralizationParams

__all__ = ["Verdict"]


class Verdict:
    """The episodes' learning-curve values, and the judgement of the plan (the module docstring)."""

    def __init__(self, params: GeneralizationParams, events: Events):
        self.p, self.events = params, events
        self.steps, self.start = 0, 0.0  # this episode's steps so far, and the creator's cost at its first
        self.before: list[float] = [0.0, 0]  # the episodes without a plan: the sum of their values, their count
        self.after: list[float] = []  # the episodes since the plan was made, until it is judged
        self.judged = False  # the plan of the chain was judged (and kept)
        #: the live baby schemata the next generalization waits for (None: ``generalization.min_schemata``)
        self.min_schemata: int | None = None

    def observe(self, cost: float) -> None:
        """One step of the episode; ``cost``: the creator's ``|goal − target|`` now."""
        if self.steps == 0:
            self.start = cost
        self.steps += 1

    def episode_end(self, planned: int | None) -> bool | None:
        """The episode's value into the record; ``planned``: the level holding the chain's plan (None: no
        plan).  True when the plan is to be dropped now, False when it was judged and kept, None when
        nothing was judged."""
        if not self.steps:
            return None
        value, self.steps = self.start / self.steps, 0
        if planned is None:
            self.before[0] += value
            self.before[1] += 1
            self.after, self.judged = [], False
            return None
        if self.judged or self.p.judge_after is None:
            return None
        self.after.append(value)
        w = self.p.judge_window
        if len(self.after) < self.p.judge_after:
            return None
        total, n = self.before
        base = total / n if n else sum(self.after[:w]) / w
        now = sum(self.after[-w:]) / w
        drop = now <= (1 + self.p.judge_margin) * base
        self.events("plan judged", planned, None, before=base, after=now, kept=not drop)
        self.judged, self.after = True, []
        return drop

    def dropped(self, alive: int) -> None:
        """The plan was dropped with ``alive`` live baby schemata at the creator's level: the next
        generalization waits for twice as many (at least twice ``generalization.min_schemata``)."""
        self.min_schemata = 2 * max(alive, self.min_schemata or self.p.min_schemata)
        self.judged = False

    def records(self) -> dict:
        """What the knowledge base keeps, so that a resumed learner judges as one run would."""
        return {
            "steps": self.steps,
            "start": self.start,
            "before": list(self.before),
            "after": list(self.after),
            "judged": self.judged,
            "min_schemata": self.min_schemata,
        }

    def load(self, r: dict | None, planned: bool) -> None:
        """The record :meth:`records` gave; None from a knowledge base written before plans were judged,
        whose plan (``planned``) then counts as judged and kept."""
        if not r:
            self.judged = planned
            return
        self.steps, self.start = int(r["steps"]), float(r["start"])
        self.before = [float(r["before"][0]), int(r["before"][1])]
        self.after = [float(v) for v in r["after"]]
        self.judged = bool(r["judged"])
        self.min_schemata = None if r["min_schemata"] is None else int(r["min_schemata"])
