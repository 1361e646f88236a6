"""Parameters of the ``schema-learner`` component (validated pydantic models).

Every threshold on Δgoodness is dimensionless: in units of the running mean
|Δgoodness| of the level it applies to, because the learner does not know the
units of its goal (metres, radians, or anything else).
"""

from __future__ import annotations

from typing import Annotated, Literal

import pydantic
from pydantic import Field

from astrobaby.cosim.params import Params

__all__ = ["ActionParams", "LearnerParams"]

PosInt = Annotated[int, Field(gt=0)]
Fraction = Annotated[float, Field(gt=0, le=1)]


class ActionParams(Params):
    """Actuator channels: bounds and the levels a command can take.

    ``levels`` >= 2 equally spaced values from ``low`` to ``high`` (5 gives
    -1, -1/2, 0, 1/2, 1 for the default bounds), so that bang-bang is something
    the learner discovers, not something the action set imposes.
    """

    low: float | list[float] = -1.0
    high: float | list[float] = 1.0
    levels: Annotated[int, Field(ge=5)] = 5


class LearnerParams(Params):
    """Parameters of the multiresolutional schema learner (see the module docstrings of controller/)."""

    percept_size: PosInt
    action_size: PosInt
    action: ActionParams = ActionParams()
    target: float = 0.0
    # perception (resolution rho: quanta per standard deviation, time lag, nesting)
    bins: Annotated[float, Field(gt=0)] = 1.0
    lag: PosInt = 1
    scales: Annotated[int, Field(ge=1, le=8)] = 4
    min_depth: Annotated[int, Field(ge=0)] = 1
    calibration_steps: PosInt = 100
    context_change: bool = False   # the context as the change over the lag, on its own quanta
    # bootstrap and baby schemata
    hold: PosInt = 2
    # the random signal: to every channel; to one at a time (the others at mid-range); or to one at a
    # time as a doublet -- a random command, then its mirror about mid-range, so that it sums to nothing
    explore: Literal["all", "one", "doublet"] = "all"
    desired: Annotated[float, Field(ge=0)] = 0.5
    schema_scale: Annotated[int, Field(ge=0)] = 0   # baby schemata's cells: this many nested scales coarser
    reencounter: bool = False      # a schema is refined whenever its situation and action recur, not only at random
    anticipation: Annotated[float, Field(ge=0)] = 0.0   # lags ahead a passed goal's value is judged
    goal_anticipation: Annotated[float, Field(ge=0)] = 0.0   # the same for the creator's goal
    refine: Annotated[float, Field(ge=1)] = 8.0        # a new finer level's resolution / its parent's
    min_evidence: PosInt = 2       # experiences of a command in a situation before it is typical
    significance: Annotated[float, Field(ge=0)] = 0.0   # standard errors a typical command must win by
    typical_desired: float | None = None   # mean Δgoodness a typical command needs (None: ``desired``)
    # each acting level gives the bootstrap's random signal to its own channels where it has no rule, also
    # where a coarser plan is met (the finer level "starts again to give random commands", Sec. III)
    level_bootstrap: bool = False
    # generalization
    random_moves: Annotated[int, Field(ge=0)] = 0
    generalize_every: PosInt = 100
    min_schemata: PosInt = 600
    fuzzy: Annotated[float, Field(gt=0)] = 0.6
    share: Fraction = 0.05
    cover: Fraction = 0.8
    max_bad_inside: Fraction = 0.3
    simplicity: Annotated[float, Field(ge=0)] = 0.15
    max_levels: Annotated[int, Field(ge=1)] = 2
    sequence: bool = False         # a plan's sub-goals pursued one at a time, in order, each by its own level
    focus: Fraction | None = None  # a level commands the channels whose relevance is this share of the best's
    # relevance for ``focus`` judged from the experiences whose command was the random signal only
    focus_explored: bool = False
    trials: PosInt = 5000          # with ``focus_explored``: recent steps a new level's relevance is judged on
    # with ``sequence``: every sub-goal of a plan pursued at once, each by its level on the channels that
    # matter most to it (with ``focus``: a channel wanted by several levels goes to the one it matters
    # most to, relative to that level's most relevant channel); the plan's level acts once all are met
    parallel: bool = False
    met_fraction: Fraction = 1.0   # a sub-goal of a sequence is met within this fraction of its band
    # with ``sequence``: a sub-goal's level keeps commanding its channels where the sub-goal is met (at its
    # own, finer resolution |f - c| is not 0 there), the plan's level fills the others
    pursue_met: bool = False
    # with ``sequence``: while a sub-goal is pursued, the channels its level does not command take the
    # command that disturbed the coarser goal least (its "quiet" command), not a random signal
    # (``mid``: the mid-range command, the rest command of ``explore: one``)
    quiet: bool | Literal["mid"] = False
    refine_goals: bool = False     # a passed goal's c follows its plan's refined c
    extend_plans: bool = False     # look for further conjuncts of a plan among its evidence
    evidence: PosInt = 3000        # experiences with a plan met, kept for extending it
    # Bayes-estimator pruning and promotion
    bayes_pruning: bool = False
    kill_threshold: Fraction = 0.35
    promote: Fraction = 0.7
    min_trials: PosInt = 5
    # knowledge base
    knowledge_base: str = "kb.sqlite"
    run_dir: str | None = None
    resume: bool = False
    frozen: bool = False           # act on what it knows (and the bootstrap), learn nothing, write nothing
    seed: int = 0

    @pydantic.model_validator(mode="after")
    def _bounds(self) -> "LearnerParams":
        for name in ("low", "high"):
            v = getattr(self.action, name)
            if isinstance(v, list) and len(v) != self.action_size:
                raise ValueError(f"action.{name}: {len(v)} values for action_size {self.action_size}")
        for name in ("pursue_met", "quiet", "parallel"):
            if getattr(self, name) and not self.sequence:
                raise ValueError(f"{name} needs sequence: true (it acts on a plan's string of sub-goals)")
        if self.focus_explored and self.focus is None:
            raise ValueError("focus_explored needs focus (it says how the channels a level commands are judged)")
        if self.min_depth >= self.scales:
            raise ValueError(f"min_depth must be < scales ({self.scales})")
        return self
