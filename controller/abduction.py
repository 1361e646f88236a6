"""Abduction of baby schemata, their refinement, and the experience statistics of each level.

Sec. III: after a random move whose Δgoodness is beyond the desired threshold, "IF (percept(n-1) ∧
percept(n) ∧ Δgoodness desired) THEN action" -- a baby schema, by abduction; a schema that acts
again is refined by the new experience, and the Bayes estimator
(:mod:`~astrobaby.controller.pruning`) kills or promotes it.  Every experience also adds to each
level's typical-action statistics (:class:`~astrobaby.controller.typical.TypicalActions`), which
the decision reads.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .events import Events
from .experience import Experience
from .interface import CommandLevels
from .levels import Level
from .parameters import LearnerParams
from .perception import Perception
from .pruning import BayesPruning
from .schema import Schema

__all__ = ["Abduction"]


class Abduction:
    """Makes, refines and judges the schemata of the levels; counts them (``created``, ``killed``)."""

    def __init__(
        self, params: LearnerParams, grid: np.ndarray, perception: Perception, events: Events, clock: Callable[[], int]
    ):
        self.p, self.grid, self.perception, self.events, self.clock = params, grid, perception, events, clock
        self.pruning = BayesPruning(
            params.pruning.bayes, params.pruning.kill_threshold, params.pruning.promote, params.pruning.min_trials
        )
        self.command_levels = CommandLevels(grid)
        self.next_id = 1
        self.created = 0
        self.killed = 0

    def counts(self) -> dict[str, int]:
        """The records of the schemata's numbering, for the knowledge base."""
        return {"next_id": self.next_id, "created": self.created, "killed": self.killed}

    def load_counts(self, next_id: int, created: int, killed: int) -> None:
        self.next_id, self.created, self.killed = next_id, created, killed

    def uncount(self, schemata: list) -> None:
        """Schemata dropped with their level (made anew): no longer counted (their numbers stay used)."""
        self.created -= len(schemata)
        self.killed -= sum(s.killed for s in schemata)

    def learn(
        self, chain: list[Level], level: Level, e: Experience, dg: float, explored: np.ndarray | None = None
    ) -> None:
        """One experience: the statistics of every level of ``chain``; then, at ``level`` (the one
        pursuing, Δgoodness ``dg`` there), refine the schema that acted, or abduce a baby schema
        from a random move.  ``explored``: the channels the random signal gave (``attention.explored``)."""
        levels = np.array(self.command_levels(e.action), dtype=np.int64)  # as the statistics' kernels take them
        for lv, d in zip(chain, e.dgoodness):
            key = self.perception.key(e.percept, e.context, lv.channels, lv.fine)
            if explored is None:
                lv.typical.add(key, levels, d)
            else:
                lv.typical.learn(key, levels, d, explored)
        acted = e.acted
        if isinstance(acted, Schema) and acted.level == level.id and not acted.killed:
            self.refine(acted, level, e, dg)
        elif acted is None and abs(dg) > self.p.abduction.desired:
            self.abduce(level, e, dg)
        elif acted is not None and self.p.abduction.reencounter:
            self.abduce(level, e, dg, create=False)

    def abduce(self, level: Level, e: Experience, dg: float, create: bool = True) -> None:
        """IF (percept(n-1) ∧ percept(n) ∧ Δgoodness desired) THEN action -- or refine its twin
        (the schema of this situation and action, met again).  Its situation is the cell
        ``abduction.schema_scale`` nested scales coarser than the level's finest."""
        key = self.perception.key(e.percept, e.context, level.channels, level.fine)
        if self.p.abduction.schema_scale:
            shift = self.p.abduction.schema_scale
            key = tuple([k >> shift for k in key])
        command = e.action.tolist()  # compared as plain lists: a handful of numbers, many times a step
        for s in level.index.exact(key):
            if s.action.tolist() == command:
                if not s.killed:
                    self.refine(s, level, e, dg)
                return
        if not create:
            return
        s = Schema(
            self.next_id,
            level.id,
            key,
            e.action.copy(),
            e.percept.copy(),
            e.context.copy(),
            self.clock(),
            desired=self.p.abduction.desired,
        )
        self.next_id += 1
        self.created += 1
        s.stats.add(dg, self.p.abduction.desired)
        level.schemata.append(s)
        level.changed.append(s)
        level.index.add(s)

    def refine(self, s: Schema, level: Level, e: Experience, dg: float) -> None:
        """A re-encounter of ``s``: refined, then judged; noted among the level's changed schemata at its
        first change since the last snapshot (the knowledge base rewrites those)."""
        if s.saved:
            level.changed.append(s)
        s.refine(e.percept, e.context, dg)
        self.judge(s, level)

    def judge(self, s: Schema, level: Level) -> None:
        """The Bayes estimator's verdict on ``s`` after a use."""
        verdict = self.pruning.judge(s)
        if verdict == "killed":
            s.killed = True
            self.killed += 1
            level.typical.bar(s.key, self.command_levels(s.action))
            self.events("schema killed", level.id, s.id, estimate=s.stats.successes / s.stats.n)
        elif verdict == "promoted":
            s.promoted = True
            self.events("schema promoted", level.id, s.id, n=s.stats.n, mean=s.stats.mean)
        level.index.touch(s)
