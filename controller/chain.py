"""The chain of levels and goal passing (Sec. II-B).

The chain runs from the coarsest level to the actuator level (the last).  Level 1 pursues the
creator's goal.  When the correlation engine finds a feature the good schemata keep constant, the
actuator level becomes the coarse level "IF <empty> ∧ goal THEN make f = c" -- it keeps its
number, goal and schemata and now holds the plan -- and the plan's sub-goal "make f = c" is passed
down to a new, finer actuator level (with ``decomposition.mode`` ``string`` or ``parallel``, one
level per sub-goal of the plan's string).  A plan met (within ``decomposition.met_fraction`` of its
bands) with a good Δgoodness is refined; with
``decomposition.refine_goals`` its sub-goals follow the refined c.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from .damping import dampable
from .decision import sub_goal_levels
from .events import Events
from .experience import Experience, Trials, replay
from .generalization import Feature
from .levels import Goal, Level, Plan
from .parameters import LearnerParams
from .perception import Perception
from .situations import NestedIndex
from .typical import TypicalActions
from .verdict import Verdict

__all__ = ["Chain"]


class Chain:
    """The levels of resolution, coarsest first (``levels``), and the passing of goals down them."""

    def __init__(
        self,
        params: LearnerParams,
        levels_per_channel: int,
        perception: Perception,
        events: Events,
        clock: Callable[[], int],
    ):
        self.p, self.perception, self.events, self.clock = params, perception, events, clock
        #: recent steps, for a new level's relevance (``attention.explored``) and a stage-3 level's first
        #: statistics, kept while such levels can be made (:attr:`keeping`)
        self.trials = Trials(params.attention.trials)
        self.levels_per_channel = levels_per_channel
        fixed = params.decomposition.goal_anticipation
        self.levels = [self.level(1, Goal((), params.target, anticipation=fixed or 0.0), 0)]
        self.next_level = 2  # levels count from 1: level 1 pursues the creator's goal
        #: the creator's goal is judged ahead: it was seen to pass its target (:meth:`watch`)
        self.goal_ahead = False
        self._side = 0.0  # the sign of the creator's error at this episode's last step (0: none yet)
        self.verdict = Verdict(params.generalization, events)  # the plan judged

    def level(
        self, id_: int, goal: Goal, step: int, channels: tuple[int, ...] | None = None, fine: float = 1.0
    ) -> Level:
        """A new actuator level (no schemata yet) pursuing ``goal``."""
        p = self.p
        return Level(
            id_,
            goal,
            step,
            index=NestedIndex(p.perception.scales, p.perception.min_depth),
            channels=channels,
            fine=fine,
            typical=TypicalActions(
                p.action_size,
                self.levels_per_channel,
                p.perception.scales,
                p.perception.min_depth,
                p.decision.min_evidence,
                p.decision.significance,
                p.abduction.schema_scale,
                p.perception.min_depth if p.attention.explored else 0,  # the scales anything reads
            ),
        )

    def load(
        self,
        levels: list[Level],
        next_level: int,
        trials: list | None = None,
        goal_ahead: bool = False,
        verdict: dict | None = None,
    ) -> None:
        """The chain of a knowledge base (:func:`~astrobaby.controller.store.restore`), the trials
        it kept, whether the creator's goal was judged ahead, and the record of the plan's judgement."""
        self.levels, self.next_level, self.goal_ahead = levels, next_level, goal_ahead
        if trials:
            self.trials.load(trials)
        self.verdict.load(verdict, levels[0].plan is not None)

    @property
    def actuator(self) -> Level:
        """The level that collects baby schemata: the finest of stages 1 and 2 (stage 3's levels, at
        the chain's end, collect none)."""
        for lv in reversed(self.levels):
            if lv.within is None:
                return lv
        raise AssertionError("a chain holds the creator's level")

    def depth(self) -> int:
        """Levels with a plan, plus the actuator level."""
        return 1 + sum(lv.plan is not None for lv in self.levels)

    @property
    def keeping(self) -> bool:
        """The recent steps are kept (with ``attention.explored``): a goal can still be passed, or (with
        ``damping.form``) a stage-3 level still formed, which replays them (:meth:`damp`)."""
        if self.growing:
            return True
        return self.p.damping.form and any(lv.hold is None and dampable(lv) for lv in sub_goal_levels(self.levels))

    @property
    def growing(self) -> bool:
        """A goal can still be passed (fewer than ``generalization.max_levels`` levels deep): the
        trials may still be replayed."""
        return self.depth() < self.p.generalization.max_levels

    # -- the creator's goal ---------------------------------------------------------------

    def watch(self, goal: float) -> list | None:
        """The creator's goal judged ahead from the step its value ``goal`` is first seen on the other
        side of its target than at an earlier step of the same episode (with
        ``decomposition.goal_anticipation`` null).  At that step (the Δgoodness so far is another
        cost's) it returns the schemata dropped, else None: while no goal was passed yet, level 1
        starts over (its schemata and experience statistics were judged with the other cost); after,
        it keeps its plan and evidence (none dropped) and its Δgoodness scale starts over.

        An error that changes sign can be overshot, and what stops at the target is braking, which
        the Δgoodness of the value as it is never rewards (judged ``decomposition.anticipation`` lags
        ahead, as a passed goal "make f = c" is, it does); a goal that never passes its target (a
        magnitude brought to 0) is judged as it is.  The learner's own data decide, once.
        """
        self.verdict.observe(abs(goal - self.p.target))
        if self.goal_ahead or self.p.decomposition.goal_anticipation is not None:
            return None
        error = goal - self.p.target
        side = 1.0 if error > 0 else -1.0 if error < 0 else 0.0
        crossed = side * self._side < 0
        if side:
            self._side = side
        if not crossed:
            return None
        self.goal_ahead = True
        first = self.levels[0]
        h = self.p.decomposition.anticipation
        goal = replace(first.goal, anticipation=h)
        dropped = []
        if len(self.levels) == 1:  # no goal passed yet: its evidence, judged with another cost, goes
            dropped = first.schemata
            self.levels[0] = self.level(first.id, goal, self.clock())
        else:  # the plans stay; the goal's Δgoodness is in new units
            first.goal, first.scale, first.seen = goal, 0.0, 0
        self.events("goal judged ahead", first.id, None, anticipation=h, dropped=len(dropped))
        return dropped

    def new_episode(self) -> list:
        """An episode starts: the trials mark the restart, the creator's error's sign at the last step
        is forgotten, and the plan is judged (:mod:`~astrobaby.controller.verdict`).  Returns the
        schemata dropped with a plan of no use (none: an empty list)."""
        self.trials.append(None)
        self._side = 0.0
        first = self.levels[0]
        if self.verdict.episode_end(first.id if first.plan is not None else None):
            self.verdict.dropped(sum(not s.killed for s in first.schemata))
            return self.drop_plan()
        return []

    # -- plans --------------------------------------------------------------------------

    def refine_plans(self, e: Experience) -> None:
        """Each level whose plan the experience met within ``decomposition.met_fraction`` of its bands: its
        plan refined when the experience was good.  Over the whole band the good experiences are wherever
        the policy holds f, and their mean drifts away from c; within the fraction it stays near."""
        p = self.p
        desired, fraction = p.abduction.desired, p.decomposition.met_fraction
        for lv, dgl in zip(self.levels, e.dgoodness):
            plan = lv.plan
            if plan is not None and dgl > desired and plan.met(e.percept, e.context, fraction):
                plan.refine(plan.values(e.percept, e.context), e.action)
                if p.decomposition.refine_goals:
                    self.refine_goals(plan)

    def refine_goals(self, plan: Plan) -> None:
        """The sub-goals "make f = c" take their plan's refined c (Sec. III: "sensor_n is not exactly
        zero but a small number; this number is refined every time the same schema is encountered")."""
        where = {f: i for i, f in enumerate(plan.features)}
        c = plan.c.tolist()
        for lv in sub_goal_levels(self.levels):
            g = lv.goal
            if all(f in where for f in g.features):
                lv.goal = g.with_target(tuple(c[where[f]] for f in g.features))
                if lv.hold is not None:  # stage 3's "make f = c and df = 0" follows the c
                    h = lv.hold.goal
                    lv.hold.goal = h.with_target((lv.goal.target[0], *h.target[1:]))

    # -- goal passing -------------------------------------------------------------------

    def pass_goal(self, finding, alive: list, x: np.ndarray, k: np.ndarray, g: np.ndarray) -> None:
        """Create "IF <empty> ∧ goal THEN make f = c"; the goal moves down, "make f = c" up."""
        inside = np.ones(len(alive), dtype=bool)
        for f, c, b in zip(finding.features, finding.c, finding.band):
            inside &= np.abs(f.values(x, k) - c) <= b
        good = (g > self.p.abduction.desired) & inside
        pool = [s.action for s, ok in zip(alive, good) if ok] or [s.action for s in alive]
        plan = Plan(
            finding.features, np.array(finding.c), np.array(finding.band), np.mean(pool, axis=0), len(pool)
        )  # G: equal-weight averaging
        old = self.actuator  # it keeps its number, goal and evidence, and now holds the plan
        coarse = Level(
            old.id, old.goal, old.created, plan=plan, channels=old.channels, typical=old.typical, fine=old.fine
        )
        coarse.schemata, coarse.changed = old.schemata, old.changed  # the evidence stays with the goal it served
        coarse.scale, coarse.seen = old.scale, old.seen
        self.levels[self.levels.index(old)] = coarse
        self.events.found(coarse.id, finding)
        d = self.p.decomposition
        goals = plan.subgoals(d.anticipation) if d.sequence else [plan.subgoal(d.anticipation)]
        for goal in goals:
            self.sub_level(coarse, goal)

    def drop_plan(self) -> list:
        """The plan judged of no use (:mod:`~astrobaby.controller.verdict`): the creator's level is the
        actuator level again, with its schemata and experience statistics, and the finer levels go.
        Returns their schemata (no longer counted)."""
        first, gone = self.levels[0], self.levels[1:]
        lv = self.level(first.id, first.goal, first.created, first.channels, first.fine)
        lv.typical, lv.schemata, lv.changed = first.typical, first.schemata, first.changed
        lv.scale, lv.seen = first.scale, first.seen  # its channels: the attention's again
        for s in lv.schemata:
            lv.index.add(s)
        self.levels = [lv]
        self.trials = Trials(self.p.attention.trials)  # a new level replays the steps from now on
        self.events("plan dropped", lv.id, None, plan=first.plan.describe(), levels=[g.id for g in gone])
        return [s for g in gone for s in g.schemata]

    def sub_level(self, coarse: Level, goal: Goal) -> Level:
        """A new finer actuator level at the end of the chain, pursuing ``goal`` for ``coarse``."""
        channels = tuple(sorted({i for f in goal.features for i in f.channels}))
        fine = self.level(self.next_level, goal, self.clock(), channels, coarse.fine * self.p.perception.refine)
        self.next_level += 1
        self.levels.append(fine)
        if self.p.attention.explored:  # what the random signal's trials did to this goal, at once
            for percept, context, levels, random, dg in replay(fine, self.trials):
                fine.typical.explore(self.perception.key(percept, context, channels, fine.fine), levels, dg, random)
        self.events("level created", fine.id, None, goal=goal.describe())
        self.events("goal passed", fine.id, None, coarse=coarse.id, goal=goal.describe())
        return fine

    def damp(self, bangbang: Level, saturated: float) -> Level:
        """Stage 3 (:mod:`~astrobaby.controller.damping`): a new level at the chain's end with the goal
        "make f = c and df = 0" of the bang-bang level's goal "make f = c" (f a percept channel): f's
        band, and df's, the met fraction of the bang-bang level's band (``decomposition.met_fraction``;
        df is f's change over the lag, in f's units); its situations are the bang-bang level's cells.
        ``saturated``: the share of the level's rule commands at a bound, for the event."""
        (f,) = bangbang.goal.features
        g = bangbang.goal
        band = g.band[0] * self.p.decomposition.met_fraction
        goal = Goal(
            (f, Feature("delta", f.channels)), (g.target[0], 0.0), (band, band), self.p.decomposition.anticipation
        )
        fine = self.level(self.next_level, goal, self.clock(), bangbang.channels, bangbang.fine)
        fine.within, fine.commands = bangbang.id, bangbang.commands
        bangbang.hold = fine
        if self.p.attention.explored:  # the recent steps judged by its goal: its first statistics
            for percept, context, levels, random, dg in replay(fine, self.trials):
                key = self.perception.key(percept, context, fine.channels, fine.fine)
                fine.typical.learn(key, np.asarray(levels, dtype=np.int64), dg, np.asarray(random, dtype=bool))
        self.next_level += 1
        self.levels.append(fine)
        self.events("level created", fine.id, None, goal=goal.describe())
        self.events(
            "bang-bang goal passed",
            fine.id,
            None,
            coarse=bangbang.id,
            goal=goal.describe(),
            channels=list(f.channels),
            saturated=saturated,
        )
        return fine

    def describe(self) -> list[dict]:
        """The levels for a run's summary: id, goal, plan and the channels each commands."""
        return [
            {
                "id": lv.id,
                "goal": lv.goal.describe(),
                "plan": lv.plan.describe() if lv.plan else None,
                "commands": None if lv.commands is None else np.flatnonzero(lv.commands).tolist(),
                **({} if lv.within is None else {"within": lv.within}),
            }
            for lv in self.levels
        ]
