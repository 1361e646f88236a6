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

    ``levels`` >= 5 equally spaced values from ``low`` to ``high`` (5 gives
    -1, -1/2, 0, 1/2, 1 for the default bounds), so that bang-bang is something
    the learner discovers, not something the action set imposes.
    """

    low: float | list[float] = Field(
        -1.0, description="Lowest command of every actuator channel, or one value per channel (``action_size`` values)."
    )
    high: float | list[float] = Field(
        1.0, description="Highest command of every actuator channel, or one value per channel (``action_size`` values)."
    )
    levels: Annotated[int, Field(ge=5)] = Field(
        5,
        description="Command values per channel, equally spaced from ``low`` to ``high``; the middle one (index "
        "``levels // 2``) is the mid-range command.",
    )


class LearnerParams(Params):
    """Parameters of the multiresolutional schema learner (see the module docstrings of controller/).

    Each field's ``description`` is documentation (docs/learner.md's option reference is generated from them).
    """

    percept_size: PosInt = Field(
        description="Channels of the ``percept`` input (numbers whose meaning the learner is not told)."
    )
    action_size: PosInt = Field(description="Channels of the ``action`` output (actuator commands).")
    action: ActionParams = Field(ActionParams(), description="Bounds and command levels of the actuator channels.")
    target: float = Field(
        0.0,
        description="The value the ``goal`` input is to be brought to: the creator's cost is ``|goal - target|`` "
        "(in the goal's unit).",
    )
    # perception (resolution rho: quanta per standard deviation, time lag, nesting)
    bins: Annotated[float, Field(gt=0)] = Field(
        1.0,
        description="Quanta per standard deviation of a percept channel: a channel's quantum is its spread over "
        "the calibration steps divided by ``bins`` (the first level's spatial resolution).",
    )
    lag: PosInt = Field(
        1, description="Steps: the context is the percept this many steps ago (the time part of the resolution)."
    )
    scales: Annotated[int, Field(ge=1, le=8)] = Field(
        4,
        description="Nested resolutions of the situation search: a cell at scale k is 2^k finest cells wide per "
        "channel; a search descends from the coarsest to the finest.",
    )
    min_depth: Annotated[int, Field(ge=0)] = Field(
        1, description="Coarsest scale (0 = the coarsest) whose cells may answer a situation search; below ``scales``."
    )
    calibration_steps: PosInt = Field(
        100,
        description="Steps whose percepts set the quanta; until they are over the learner gives the bootstrap's "
        "random signal and learns nothing (the ``random-policy`` component type gives that signal for ever).",
    )
    context_change: bool = Field(
        False,
        description="The context enters a situation as the change ``percept - context`` over the lag, on quanta "
        "calibrated from the change's own spread, instead of as the old percept on the percept's "
        "quanta.",
    )
    # bootstrap and baby schemata
    hold: PosInt = Field(2, description="Steps each command of the bootstrap's random signal is held.")
    explore: Literal["all", "one", "doublet"] = Field(
        "all",
        description="The bootstrap's random signal: ``all``, a random command to every channel; ``one``, to one "
        "channel at a time, the others at mid-range; ``doublet``, as ``one``, then its mirror about "
        "mid-range, so that it sums to nothing.",
    )
    desired: Annotated[float, Field(ge=0)] = Field(
        0.5,
        description="The user's threshold on Δgoodness, in units of the level's running mean |Δgoodness|: a "
        "random move whose |Δgoodness| exceeds it becomes a baby schema, a use above it is a success, "
        "and a schema or plan is used and refined while its Δgoodness is above it.",
    )
    schema_scale: Annotated[int, Field(ge=0)] = Field(
        0,
        description="Baby schemata's situation cells are this many nested scales coarser than the level's finest "
        "cells (each scale twice as wide per channel; 0: the finest).",
    )
    reencounter: bool = Field(
        False,
        description="A schema is refined whenever its situation and action recur, also when a level's rule chose "
        "the action (otherwise only when the bootstrap's random signal repeats it).",
    )
    anticipation: Annotated[float, Field(ge=0)] = Field(
        0.0,
        description='Lags ahead a passed goal\'s value ("make f = c") is judged, extrapolated from its change '
        "over the lag: v + h (v - v_lag); damps the commands.",
    )
    goal_anticipation: Annotated[float, Field(ge=0)] = Field(
        0.0, description="Lags ahead the creator's goal is judged, as ``anticipation`` for passed goals."
    )
    refine: Annotated[float, Field(ge=1)] = Field(
        8.0,
        description="A new finer level's spatial resolution relative to its parent's (its quanta are divided by this).",
    )
    min_evidence: PosInt = Field(
        2,
        description="Experiences of a command level in a situation cell before that cell can name the channel's "
        "typical command (at least two command levels must have them).",
    )
    significance: Annotated[float, Field(ge=0)] = Field(
        0.0,
        description="Standard errors by which a typical command's mean Δgoodness must beat the channel's pooled "
        "mean in its cell (0: no such test).",
    )
    typical_desired: float | None = Field(
        None, description="Mean Δgoodness a typical command needs, in the level's units (None: ``desired``)."
    )
    level_bootstrap: bool = Field(
        False,
        description="Each acting level gives the bootstrap's random signal to its own channels where it has no "
        'rule, also where a coarser plan is met (the finer level "starts again to give random '
        'commands", Sec. III).',
    )
    # generalization
    random_moves: Annotated[int, Field(ge=0)] = Field(
        0, description="Steps before the correlation engine first runs (the paper's case 2: 1000 random moves first)."
    )
    generalize_every: PosInt = Field(
        100,
        description="Steps between runs of the correlation engine (and, with ``focus``, of the choice of each "
        "level's channels).",
    )
    min_schemata: PosInt = Field(
        600,
        description="Live baby schemata the actuator level needs before the correlation engine looks at them "
        "(with ``extend_plans``, also the evidence a plan needs before it is extended).",
    )
    fuzzy: Annotated[float, Field(gt=0)] = Field(
        0.6,
        description="A feature is kept constant when its fuzzy band is at most this fraction of its standard "
        "deviation over all schemata.",
    )
    share: Fraction = Field(
        0.05,
        description="Fraction of the schemata, by mean Δgoodness, taken as the good ones (the top) and as the bad "
        "ones (the bottom); at least 3 each.",
    )
    cover: Fraction = Field(
        0.8,
        description="A feature's fuzzy band is the half-width around c (the good schemata's mean) that holds this "
        "fraction of the good schemata's values.",
    )
    max_bad_inside: Fraction = Field(
        0.3,
        description="A feature is a good characteristic only when at most this fraction of the bad schemata lie "
        "inside its band.",
    )
    simplicity: Annotated[float, Field(ge=0)] = Field(
        0.15,
        description="Score margin (fraction of the good schemata inside the band minus fraction of the bad): "
        "every single channel within it of the best channel's score is kept; a compound feature (a "
        "delta or a pair) only when it beats every channel by it.",
    )
    max_levels: Annotated[int, Field(ge=1)] = Field(
        2,
        description="Depth of the plan hierarchy: the correlation engine makes a new plan from the baby schemata "
        "while there are fewer than ``max_levels - 1`` plans (2: one generalization).",
    )
    sequence: bool = Field(
        False,
        description="A plan's sub-goals (one per feature) are pursued as a string, one at a time in order, each "
        'by its own level, instead of as one goal "make f = c" of the next finer level.',
    )
    focus: Fraction | None = Field(
        None,
        description="Each level commands only the channels whose relevance (a z-score of how much the command "
        "explains Δgoodness) is at least this share of its most relevant channel's (None: every "
        "channel it has a typical command for).",
    )
    focus_explored: bool = Field(
        False,
        description="Relevance for ``focus`` judged only from the experiences whose command was the random "
        "signal; a level's channels are set once its best z-score reaches 3, and a new level judges "
        "the last ``trials`` steps at once. Needs ``focus``.",
    )
    trials: PosInt = Field(
        5000,
        description="With ``focus_explored``: the recent steps kept, and replayed to judge a new level's relevance.",
    )
    parallel: bool = Field(
        False,
        description="With ``sequence``: every sub-goal of a plan pursued at once, each by its level on the "
        "channels that matter most to it (with ``focus``: a channel wanted by several levels goes to "
        "the one it matters most to, relative to that level's most relevant channel); the plan's "
        "level acts once all are met.",
    )
    met_fraction: Fraction = Field(
        1.0,
        description="With ``sequence``: a sub-goal counts as met within this fraction of its band (the plan's "
        "level acts only once its sub-goals are met).",
    )
    pursue_met: bool = Field(
        False,
        description="With ``sequence``: a sub-goal's level keeps commanding its channels where the sub-goal is "
        "met (at its own, finer resolution |f - c| is not 0 there); the plan's level fills the "
        "others.",
    )
    quiet: bool | Literal["mid"] = Field(
        False,
        description="With ``sequence``: while a sub-goal is pursued, the channels its level does not command take "
        'the command that disturbed the coarser goal least (its "quiet" command), not a random '
        "signal (``mid``: the mid-range command, the rest command of ``explore: one``).",
    )
    refine_goals: bool = Field(
        False,
        description="A passed goal's c follows its plan's c, which is refined by averaging over the good "
        "experiences with the plan met.",
    )
    extend_plans: bool = Field(
        False,
        description="Look for further conjuncts of a plan (the correlation engine over its recent ``evidence``); "
        "a conjunct becomes one more sub-goal.",
    )
    evidence: PosInt = Field(
        3000,
        description="With ``extend_plans``: the recent experiences with a plan met that are kept for extending it.",
    )
    # Bayes-estimator pruning and promotion
    bayes_pruning: bool = Field(
        False,
        description="Kill schemata whose Bayes estimate of success, (successes + 1) / (uses + 2), is below "
        "``kill_threshold`` (the paper's case 3); promotion happens either way.",
    )
    kill_threshold: Fraction = Field(
        0.35,
        description="With ``bayes_pruning``: the Bayes estimate of success below which a schema with "
        "``min_trials`` uses is killed.",
    )
    promote: Fraction = Field(
        0.7, description="The Bayes estimate of success at or above which a baby schema is promoted."
    )
    min_trials: PosInt = Field(5, description="Uses of a schema before it is judged (killed or promoted).")
    # knowledge base
    knowledge_base: str = Field(
        "kb.sqlite", description="File name of the knowledge base (SQLite) in the run's folder."
    )
    run_dir: str | None = Field(
        None,
        description="The run's results folder, where the knowledge base is kept (set by the master; None: none is "
        "kept).",
    )
    resume: str | None = Field(
        None,
        description="The folder of an earlier run whose knowledge base this learner continues from: copied into "
        "``run_dir`` (left in place when it is ``run_dir``) when the learner is made (set by the "
        "master from ``--resume``; None: a fresh start).",
    )
    frozen: bool = Field(
        False,
        description="Act on what the knowledge base holds (and the bootstrap where it knows nothing), learn "
        "nothing, write nothing.",
    )
    seed: int = Field(
        0,
        description="Seed of the random signal's generator; the master derives it from the scenario's seed and "
        "the component's name unless it is given.",
    )

    @pydantic.model_validator(mode="after")
    def _bounds(self) -> LearnerParams:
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
