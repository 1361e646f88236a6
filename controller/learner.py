"""The multiresolutional schema learner as a Slave (component type ``schema-learner``).

Inputs: ``percept`` (a vector of any length -- numbers, nothing else) and
``goal`` (a scalar whose difference from the parameter ``target`` is the creator's
cost).  Output: ``action`` (a vector within per-channel bounds).  Everything
the learner knows it found itself; see the modules of :mod:`astrobaby.controller` for
the mechanisms and the paper's words they implement:

* :mod:`~astrobaby.controller.perception` -- percepts and contexts at a resolution;
* :mod:`~astrobaby.controller.experience` -- experiences and Δgoodness;
* :mod:`~astrobaby.controller.schema` -- baby schemata by abduction, statistics, refinement;
* :mod:`~astrobaby.controller.situations` -- coarse-to-fine situation search;
* :mod:`~astrobaby.controller.generalization` -- the correlation engine, operator G;
* :mod:`~astrobaby.controller.levels` -- levels, goals, goal passing;
* :mod:`~astrobaby.controller.decision` -- the decision step (task decomposition) and the bootstrap;
* :mod:`~astrobaby.controller.pruning` -- the Bayes estimator;
* :mod:`~astrobaby.controller.knowledge` -- the semantic network in SQLite.

One step (``step(t, dt)``, with the percept and goal of time t set):

1. perceive: quantize the percept, keep the context;
2. learn from the last step: the experience (situation, action, result,
   Δgoodness) of the actuator level refines the schema that acted, or -- after
   a random move -- becomes a baby schema by abduction when its Δgoodness is
   beyond the desired threshold; coarser levels refine their plans;
3. every ``generalize_every`` steps after ``random_moves``: the correlation
   engine looks for a feature; a finding creates a lower-resolution level and
   passes the goal (:meth:`SchemaLearner._pass_goal`);
4. decide (:class:`~astrobaby.controller.decision.Decision`), descending the
   chain of levels (task decomposition); with no rule for the situation, the
   bootstrap: a random signal to the actuators.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from astrobaby.cosim.slave import Slave, StepStatus, Variable

from .decision import Decision, RandomSignal, command_levels, pursuing, sub_goal_levels
from .experience import Experience, Goodness, replay
from .generalization import correlate
from .knowledge import KnowledgeBase
from .levels import Goal, Level, Plan
from .parameters import LearnerParams
from .perception import Perception
from .pruning import BayesPruning
from .schema import Schema
from .situations import NestedIndex, TypicalActions
from .store import restore, snapshot, take_knowledge

__all__ = ["SchemaLearner"]


class SchemaLearner(Slave):
    """The learner.  See the module docstring."""

    #: with ``focus_explored``, a level's channels are chosen once the most relevant one's z-score is this high
    FOCUS_Z = 3.0

    def __init__(self, name: str, params: LearnerParams):
        self.name = name
        self.p = params
        n, m = params.percept_size, params.action_size
        a = params.action
        low = np.broadcast_to(np.asarray(a.low, dtype=float), (m,))
        high = np.broadcast_to(np.asarray(a.high, dtype=float), (m,))
        #: the values each actuator channel can take
        self.grid = np.linspace(low, high, a.levels).T  # (m, levels)
        self._vars = [
            Variable("percept", "input", (n,), description="sensor channels (meaning unknown)"),
            Variable("goal", "input", (), description="the goal percept; cost |goal - target|"),
            Variable("episode", "parameter", (), type="integer", description="set at an episode start"),
            Variable("action", "output", (m,), description="actuator commands"),
            Variable("n_schemata", "output", (), description="schemata alive"),
            Variable("n_killed", "output", (), description="schemata killed so far"),
            Variable("n_levels", "output", (), description="levels of resolution"),
            Variable("acting_level", "output", (), description="the level whose rule acted (-1: random)"),
            Variable(
                "command_levels",
                "output",
                (m,),
                description="per action channel, the level whose rule or plan gave its command (-1: random)",
            ),
        ]
        self.pruning = BayesPruning(params.bayes_pruning, params.kill_threshold, params.promote, params.min_trials)
        self.kb: KnowledgeBase | None = None
        if params.resume is not None:  # the earlier run's knowledge, into this run's folder
            take_knowledge(
                Path(params.resume), None if params.run_dir is None else Path(params.run_dir), params.knowledge_base
            )

    # -- Slave ------------------------------------------------------------------------

    def variables(self) -> Sequence[Variable]:
        return self._vars

    def setup(self, start_time: float) -> None:
        p = self.p
        self.perception = Perception(p.percept_size, p.bins, p.lag, p.calibration_steps, p.context_change)
        signal = RandomSignal(self.grid, np.random.default_rng(p.seed), p.explore, p.hold)
        self.decision = Decision(self.grid, p, self.perception, signal)
        self.step_count = 0
        self.killed = 0
        self.created = 0
        self.next_id = 1
        self.next_level = 2  # levels count from 1: level 1 pursues the creator's goal
        self.chain: list[Level] = [self._actuator_level(1, Goal((), p.target, anticipation=p.goal_anticipation), 0)]
        self.goodness = Goodness()
        self.percept = np.zeros(p.percept_size)
        self.goal_value = 0.0
        self.action = self.grid[:, self.grid.shape[1] // 2].copy()
        self._trials: deque = deque(maxlen=p.trials)  # recent steps, for a new level's relevance
        self.kb = self._open_kb()
        if self.kb is not None and (p.resume is not None or p.frozen):
            restore(self, self.kb)
        if self.kb is not None and p.frozen:  # frozen: it reads its knowledge, never writes it
            self.kb.close()
            self.kb = None

    def set(self, values: Mapping[str, Any]) -> None:
        for k, v in values.items():
            if k == "percept":
                self.percept = np.asarray(v, dtype=float)
            elif k == "goal":
                self.goal_value = float(v)
            elif k == "episode":
                self.new_episode()
            else:
                raise KeyError(f"{self.name}: no input or parameter called {k!r}")

    def step(self, t: float, dt: float) -> StepStatus:
        self.step_count += 1
        per = self.perception
        per.observe(self.percept)
        context = per.context
        if context is not None and per.calibrated:
            if not self.p.frozen:
                experience = self.goodness.experience(self, per.percept, context, self.goal_value)
                if experience is not None:
                    self._learn(experience)
                if self._may_generalize():
                    self._generalize()
            self.action = self.decision.decide(self.chain, per.percept, context)
        else:
            self.action = self.decision.random()
        self.goodness.remember(self, per.percept, context, self.action, self.decision.acted)
        if self.p.focus_explored and context is not None:
            self._trials.append(
                (
                    per.percept.copy(),
                    context.copy(),
                    command_levels(self.grid, self.action),
                    self.decision.explored.copy(),
                )
            )
        return StepStatus.OK

    def get(self, names: Sequence[str]) -> list[Any]:
        out = []
        for n in names:
            if n == "action":
                out.append(self.action.copy())
            elif n == "n_schemata":
                out.append(float(self.created - self.killed))
            elif n == "n_killed":
                out.append(float(self.killed))
            elif n == "n_levels":
                out.append(float(len(self.chain)))
            elif n == "acting_level":
                acted = self.decision.acted
                out.append(float(-1 if acted is None else acted.id if isinstance(acted, Level) else acted.level))
            elif n == "command_levels":
                out.append(self.decision.source.copy())
            elif n == "percept":
                out.append(self.percept.copy())
            elif n == "goal":
                out.append(self.goal_value)
            else:
                raise KeyError(f"{self.name}: no variable {n!r}")
        return out

    def reset(self, start_time: float) -> None:
        """Start over with no knowledge (the bootstrap only)."""
        self.terminate()
        self.setup(start_time)

    def terminate(self) -> None:
        if self.kb is not None:
            snapshot(self, self.kb)
            self.kb.close()
            self.kb = None

    def summary(self) -> dict[str, Any]:
        """Levels and events for the run's summary.json."""
        return {
            "levels": [
                {
                    "id": lv.id,
                    "goal": lv.goal.describe(),
                    "plan": lv.plan.describe() if lv.plan else None,
                    "commands": None if lv.commands is None else np.flatnonzero(lv.commands).tolist(),
                }
                for lv in self.chain
            ],
            "schemata": float(self.created - self.killed),
            "killed": self.killed,
            "events": list(self.events),
        }

    # -- episodes ---------------------------------------------------------------------

    def new_episode(self) -> None:
        """No experience spans an episode reset; the knowledge base is committed."""
        self.perception.restart()
        self.goodness.restart()
        self.decision.restart()
        self._trials.append(None)
        if self.kb is not None and self.step_count:
            snapshot(self, self.kb)

    # -- learning ---------------------------------------------------------------------

    def _actuator_level(
        self, id_: int, goal: Goal, step: int, channels: tuple[int, ...] | None = None, fine: float = 1.0
    ) -> Level:
        p = self.p
        return Level(
            id_,
            goal,
            step,
            index=NestedIndex(p.scales, p.min_depth),
            channels=channels,
            fine=fine,
            typical=TypicalActions(
                p.action_size, self.grid.shape[1], p.scales, p.min_depth, p.min_evidence, p.significance
            ),
        )

    @property
    def actuator(self) -> Level:
        return self.chain[-1]

    def _learn(self, e: Experience) -> None:
        """Sec. III: refine the schema that acted, or abduce a baby schema from a random move."""
        level = pursuing(self.chain, e.percept, e.context, self.p.sequence, self.p.met_fraction) or self.actuator
        dg = e.dgoodness[self.chain.index(level)]
        acted = e.acted
        levels = command_levels(self.grid, e.action)
        for lv, d in zip(self.chain, e.dgoodness):
            key = self.perception.key(e.percept, e.context, lv.channels, lv.fine)
            lv.typical.add(key, levels, d)
            if self.p.focus_explored:
                lv.typical.explore(key, levels, d, self.decision.explored)
        if isinstance(acted, Schema) and acted.level == level.id and not acted.killed:
            acted.refine(e.percept, e.context, dg)
            self._judge(acted, level)
        elif acted is None and abs(dg) > self.p.desired:
            self._abduce(level, e, dg)
        elif acted is not None and self.p.reencounter:
            self._abduce(level, e, dg, create=False)
        for lv, dgl in zip(self.chain, e.dgoodness):
            if lv.plan is not None and lv.plan.met(e.percept, e.context):
                if self.p.extend_plans:
                    lv.evidence.append((e.percept, e.context, dgl, e.action))
                    if len(lv.evidence) > self.p.evidence:
                        del lv.evidence[: len(lv.evidence) - self.p.evidence]
                if dgl > self.p.desired:
                    lv.plan.refine(lv.plan.values(e.percept, e.context), e.action)
                    if self.p.refine_goals:
                        self._refine_goals(lv.plan)

    def _refine_goals(self, plan: Plan) -> None:
        """The sub-goals "make f = c" take their plan's refined c (Sec. III: "sensor_n is not exactly
        zero but a small number; this number is refined every time the same schema is encountered")."""
        where = {f: i for i, f in enumerate(plan.features)}
        for lv in sub_goal_levels(self.chain):
            g = lv.goal
            if all(f in where for f in g.features):
                lv.goal = replace(g, target=tuple(float(plan.c[where[f]]) for f in g.features))

    def _abduce(self, level: Level, e: Experience, dg: float, create: bool = True) -> None:
        """IF (percept(n-1) ∧ percept(n) ∧ Δgoodness desired) THEN action -- or refine its twin
        (the schema of this situation and action, met again).  Its situation is the cell
        ``schema_scale`` nested scales coarser than the level's finest."""
        key = self.perception.key(e.percept, e.context, level.channels, level.fine)
        if self.p.schema_scale:
            key = tuple(k >> self.p.schema_scale for k in key)
        for s in level.index.exact(key):
            if np.array_equal(s.action, e.action):
                if not s.killed:
                    s.refine(e.percept, e.context, dg)
                    self._judge(s, level)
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
            self.step_count,
            desired=self.p.desired,
        )
        self.next_id += 1
        self.created += 1
        s.stats.add(dg, self.p.desired)
        level.schemata.append(s)
        level.index.add(s)

    def _judge(self, s: Schema, level: Level) -> None:
        verdict = self.pruning.judge(s)
        if verdict == "killed":
            s.killed = True
            self.killed += 1
            self._event("schema killed", level.id, s.id, estimate=s.stats.successes / s.stats.n)
        elif verdict == "promoted":
            s.promoted = True
            self._event("schema promoted", level.id, s.id, n=s.stats.n, mean=s.stats.mean)
        level.index.touch(s)

    def _may_generalize(self) -> bool:
        p = self.p
        return self.step_count > p.random_moves and self.step_count % p.generalize_every == 0

    def _generalize(self) -> None:
        """The correlation engine: first over the plans' evidence, then the actuator level's schemata."""
        if self.p.focus is not None:
            self._focus()
        if self.p.extend_plans:
            for lv in [lv for lv in self.chain if lv.plan is not None]:
                if self._extend(lv):
                    return
        alive = [s for s in self.actuator.schemata if not s.killed]
        depth = 1 + sum(lv.plan is not None for lv in self.chain)
        if depth >= self.p.max_levels or len(alive) < self.p.min_schemata:
            return
        x = np.array([s.percept for s in alive])
        k = np.array([s.context for s in alive])
        g = np.array([s.stats.mean for s in alive])
        finding = self._correlate(x, k, g)
        if finding is not None:
            self._pass_goal(finding, alive, x, k, g)

    def _focus(self) -> None:
        """Once the goal is passed, each level commands the channels that matter most to its goal: those
        whose relevance (:meth:`TypicalActions.relevance`) is at least ``focus`` of the most relevant one's.

        With ``focus_explored`` the relevance is read from the random signal's experiences only, and a
        level's channels are set once its best z-score reaches ``FOCUS_Z``; with ``parallel`` a channel
        wanted by several levels goes to the one for which it is most relevant relative to that
        level's best channel (the levels act at once, so a channel can serve one of them only)."""
        if len(self.chain) <= 1:
            return
        share = {}
        for lv in self.chain:
            z = lv.typical.relevance(explored=self.p.focus_explored)
            top = z.max()
            if self.p.focus_explored and top < self.FOCUS_Z:
                continue  # no clear evidence yet (or just resumed): keep what it commands
            lv.commands = (z >= self.p.focus * top) & (z > 0) if top > 0 else np.zeros(len(z), dtype=bool)
            if top > 0:
                share[lv.id] = z / top
        if self.p.parallel and len(share) > 1:  # a channel wanted by several levels: the one it matters most to
            subs = [lv for lv in self.chain if lv.id in share]
            owner = np.argmax(np.array([share[lv.id] for lv in subs]), axis=0)
            for i, lv in enumerate(subs):
                lv.commands = lv.commands & (owner == i)

    def _extend(self, level: Level) -> bool:
        """More features kept constant among the good experiences with the plan met: a conjunct."""
        p = self.p
        if len(level.evidence) < p.min_schemata:
            return False
        x = np.array([e[0] for e in level.evidence])
        k = np.array([e[1] for e in level.evidence])
        g = np.array([e[2] for e in level.evidence])
        finding = self._correlate(x, k, g, exclude=level.plan.features)
        if finding is None:
            return False
        start = len(level.plan.features)
        level.plan.extend(finding.features, np.array(finding.c), np.array(finding.band))
        level.evidence.clear()
        self._found(level.id, finding)
        if self.p.sequence:  # the string of sub-goals grows: one more level per conjunct
            for goal in level.plan.subgoals(self.p.anticipation, start):
                self._sub_level(level, goal)
            self.goodness.restart()
            return True
        i = self.chain.index(level)
        finer = self.chain[i + 1]
        goal = level.plan.subgoal(self.p.anticipation)
        if finer is self.actuator:
            self.chain[-1] = self._actuator_level(self.next_level, goal, self.step_count, level.plan.channels())
            self.next_level += 1
            finer = self.chain[-1]
            self._event("level created", finer.id, None, goal=goal.describe())
        else:
            finer.goal = goal
        self._event("goal passed", finer.id, None, coarse=level.id, goal=goal.describe())
        self.goodness.restart()
        return True

    def _correlate(self, x, k, g, exclude=()):
        """The correlation engine (Sec. II-B(3)) with this learner's settings."""
        p = self.p
        return correlate(
            x,
            k,
            g,
            fuzzy=p.fuzzy,
            share=p.share,
            cover=p.cover,
            max_bad_inside=p.max_bad_inside,
            simplicity=p.simplicity,
            exclude=exclude,
        )

    def _pass_goal(self, finding, alive, x, k, g) -> None:
        """Create "IF <empty> ∧ goal THEN make f = c"; the goal moves down, "make f = c" up."""
        inside = np.ones(len(alive), dtype=bool)
        for f, c, b in zip(finding.features, finding.c, finding.band):
            inside &= np.abs(f.values(x, k) - c) <= b
        good = (g > self.p.desired) & inside
        pool = [s.action for s, ok in zip(alive, good) if ok] or [s.action for s in alive]
        plan = Plan(
            finding.features, np.array(finding.c), np.array(finding.band), np.mean(pool, axis=0), len(pool)
        )  # G: equal-weight averaging
        old = self.actuator  # it keeps its number, goal and evidence, and now holds the plan
        coarse = Level(
            old.id, old.goal, old.created, plan=plan, channels=old.channels, typical=old.typical, fine=old.fine
        )
        coarse.schemata = old.schemata  # the evidence stays with the goal it served
        coarse.scale, coarse.seen = old.scale, old.seen
        self.chain[-1:] = [coarse]
        self._found(coarse.id, finding)
        goals = plan.subgoals(self.p.anticipation) if self.p.sequence else [plan.subgoal(self.p.anticipation)]
        for goal in goals:
            self._sub_level(coarse, goal)
        if self.p.focus is not None and self.p.focus_explored:
            self._focus()
        self.goodness.restart()

    def _sub_level(self, coarse: Level, goal: Goal) -> Level:
        """A new finer actuator level at the end of the chain, pursuing ``goal`` for ``coarse``."""
        channels = tuple(sorted({i for f in goal.features for i in f.channels}))
        fine = self._actuator_level(self.next_level, goal, self.step_count, channels, coarse.fine * self.p.refine)
        self.next_level += 1
        self.chain.append(fine)
        if self.p.focus_explored:  # what the random signal's trials did to this goal, at once
            for percept, context, levels, random, dg in replay(fine, self._trials):
                fine.typical.explore(self.perception.key(percept, context, channels, fine.fine), levels, dg, random)
        self._event("level created", fine.id, None, goal=goal.describe())
        self._event("goal passed", fine.id, None, coarse=coarse.id, goal=goal.describe())
        return fine

    # -- knowledge base ---------------------------------------------------------------

    def _open_kb(self) -> KnowledgeBase | None:
        p = self.p
        self.events: list[dict] = []
        if p.run_dir is None:
            return None
        return KnowledgeBase(Path(p.run_dir) / p.knowledge_base, fresh=p.resume is None and not p.frozen)

    def _found(self, level: int, finding) -> None:
        """One "feature found" event per feature of a finding."""
        for f, c, b, gi, bi in zip(finding.features, finding.c, finding.band, finding.good_inside, finding.bad_inside):
            self._event(
                "feature found",
                level,
                None,
                feature=f.name,
                feature_kind=f.kind,
                channels=list(f.channels),
                c=c,
                band=b,
                good_inside=gi,
                bad_inside=bi,
            )

    def _event(self, kind: str, level: int | None, schema: int | None, **detail) -> None:
        self.events.append({"step": self.step_count, "kind": kind, "level": level, "schema": schema, **detail})
        if self.kb is not None:
            self.kb.event(self.step_count, kind, level, schema, **detail)
