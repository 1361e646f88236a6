"""The multiresolutional schema learner as a Slave (component type ``schema-learner``).

Inputs ``percept`` (a vector of any length: numbers, nothing else) and ``goal`` (a scalar; the
creator's cost is ``|goal - target|``), output ``action``.  Everything it knows it found itself.
This module is the adapter; each of the paper's mechanisms is a part of its own: perception,
experience (Δgoodness), abduction (baby schemata and their refinement), generalization (the correlation
engine), the chain of levels, goal passing and the plan's judgement, attention (which channels a level commands),
re-evaluation (of the channels, when a level makes no progress), the decision policy and the bootstrap, events, and the
store (the semantic network in SQLite, records out and records in).  One step: perceive -> learn from the
last step's experience -> generalize (every ``generalization.every`` steps after ``random_moves``) -> decide.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from astrobaby.cosim.slave import Slave, StepStatus, Variable

from .abduction import Abduction
from .attention import Attention
from .chain import Chain
from .damping import Damping
from .decision import Decision, RandomSignal, pursuing
from .events import Events
from .experience import Experience, Goodness
from .generalization import Generalization
from .interface import action_grid, learner_outputs, learner_variables
from .kbfiles import RunRecords, open_knowledge, read_knowledge, take_knowledge
from .knowledge import KnowledgeBase
from .parameters import LearnerParams
from .perception import Perception
from .progress import Progress
from .store import Knowledge, snapshot

__all__ = ["SchemaLearner"]


class SchemaLearner(RunRecords, Slave):
    """The learner.  See the module docstring."""

    def __init__(self, name: str, params: LearnerParams):
        self.name, self.p = name, params
        self.grid = action_grid(params)  # (channels, levels): the values each channel can take
        self._vars = learner_variables(params)
        self.kb: KnowledgeBase | None = None
        if params.resume is not None:  # the earlier run's knowledge, into this run's folder
            take_knowledge(params.resume, params.run_dir, params.knowledge_base)

    def variables(self) -> Sequence[Variable]:
        return self._vars

    def setup(self, start_time: float) -> None:
        p, q, a = self.p, self.p.perception, self.p.attention
        self.step_count = 0
        clock = lambda: self.step_count  # noqa: E731  (every part stamps with the learner's step)
        self.perception = Perception(p.percept_size, q.bins, q.lag, q.calibration_steps, q.context_change)
        signal = RandomSignal(self.grid, np.random.default_rng(p.seed), p.bootstrap.explore, p.bootstrap.hold)
        self.decision = Decision(self.grid, p, self.perception, signal)  # the policy is chosen here, once
        self.events = Events(clock)
        self.chain = Chain(p, self.grid.shape[1], self.perception, self.events, clock)
        self.abduction = Abduction(p, self.grid, self.perception, self.events, clock)
        self.generalization = Generalization(p.generalization)
        self.damping = Damping(p.damping)
        self.attention = Attention(a.focus, a.explored, p.decomposition.mode == "parallel", self.events)
        self.progress = Progress(None if p.frozen else a.progress_window, a.progress_margin, a.explored, self.events)
        self.goodness = Goodness()
        self.percept, self.goal_value = np.zeros(p.percept_size), 0.0
        self.action = self.grid[:, self.grid.shape[1] // 2].copy()
        self._outputs = learner_outputs(self)  # the outputs' values, by name, over this setup's parts
        if p.run_dir is not None and (p.resume is not None or p.frozen):
            self._load(read_knowledge(p, self.grid, self.chain.level))  # read and checked before anything writes
        self.kb = None if p.frozen else open_knowledge(p)  # frozen: it reads its knowledge, never writes it
        self.events.kb = self.kb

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
        per.observe(self.percept)  # perceive
        dropped = None if self.p.frozen else self.chain.watch(self.goal_value)
        if dropped is not None:  # the creator's goal is judged ahead from now on
            self.goodness.restart()
            self.abduction.uncount(dropped)
        context = per.context
        if context is not None and per.calibrated:
            if not self.p.frozen:
                experience = self.goodness.experience(self.chain.levels, per.percept, context, self.goal_value)
                if experience is not None:
                    self._learn(experience)
                if self.generalization.due(self.step_count):
                    self._generalize()
            self.action = self.decision.decide(self.chain.levels, per.percept, context)
            self.progress.observe(self.chain.levels, per.percept, context)
        else:
            self.action = self.decision.random()
        self.goodness.remember(per.percept, context, self.action, self.decision.acted)
        if self.p.attention.explored and context is not None and self.chain.keeping:
            levels = self.abduction.command_levels(self.action)
            self.chain.trials.append((per.percept.copy(), context.copy(), levels, self.decision.explored.copy()))
        return StepStatus.OK

    def _learn(self, e: Experience) -> None:
        """Refine the schema that acted, or abduce a baby schema from a random move; refine the plans met."""
        levels, d = self.chain.levels, self.p.decomposition
        level = pursuing(levels, e.percept, e.context, d.sequence, d.met_fraction) or self.chain.actuator
        explored = self.decision.explored if self.p.attention.explored else None
        self.abduction.learn(levels, level, e, e.dgoodness[levels.index(level)], explored)
        self.chain.refine_plans(e)

    def _generalize(self) -> None:
        """The correlation engine over the actuator level's schemata (and each level's channels)."""
        chain, attention = self.chain, self.attention
        attention(chain.levels)
        self.damping(chain)
        found = self.generalization.of_schemata(chain.actuator.schemata, chain.depth(), chain.verdict.min_schemata)
        if found is not None:
            chain.pass_goal(*found)
            if attention.explored:
                attention(chain.levels)
            self.goodness.restart()

    def get(self, names: Sequence[str]) -> list[Any]:
        try:
            outputs = [self._outputs[n] for n in names]
        except KeyError as exc:
            raise KeyError(f"{self.name}: no variable {exc.args[0]!r}") from None
        return [f() for f in outputs]

    def reset(self, start_time: float) -> None:
        """Start over with no knowledge (the bootstrap only)."""
        self.terminate()
        self.setup(start_time)

    def terminate(self) -> None:
        if self.kb is not None:
            try:
                snapshot(self.kb, self.knowledge(), self.p)
            finally:
                self.kb.close()
                self.kb = self.events.kb = None

    def summary(self) -> dict[str, Any]:
        """Levels and events for the run's summary.json."""
        ab = self.abduction
        schemata, events = float(ab.created - ab.killed), list(self.events.items)
        return {"levels": self.chain.describe(), "schemata": schemata, "killed": ab.killed, "events": events}

    def new_episode(self) -> None:
        """No experience spans an episode reset; the knowledge is committed (unless a master keeps it)."""
        self.perception.restart()
        self.goodness.restart()
        self.decision.restart()
        self.abduction.uncount(self.chain.new_episode())  # a plan of no use goes with its levels' schemata
        self.progress.episode_end(self.chain.levels)
        if self.kb is not None and self.step_count and not self.kept_by_master:
            snapshot(self.kb, self.knowledge(), self.p)

    # -- knowledge: records out, records in ----------------------------------------------

    def knowledge(self) -> Knowledge:
        """What the knowledge base keeps of this learner."""
        c, per = self.chain, self.perception
        trials = c.trials if self.p.attention.explored and c.keeping else None
        k = (c.levels, c.next_level, self.abduction.counts(), per.quanta, per.change_quanta, self.step_count)
        return Knowledge(*k, self.decision.signal.state, trials, c.goal_ahead, c.verdict.records())

    def _load(self, k: Knowledge | None) -> None:
        if k is None:
            return
        self.chain.load(k.levels, k.next_level, k.trials, k.goal_ahead, k.verdict)
        self.abduction.load_counts(**k.counts)
        self.perception.load(k.quanta, k.change_quanta)
        self.step_count = k.step
        if k.rng is not None:  # a resumed learner's random signal goes on
            self.decision.signal.state = k.rng
