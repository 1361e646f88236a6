"""Parameters of the ``schema-learner`` component (validated pydantic models).

The defaults are the configuration that learns (learner v2): a scenario's learner
block gives the channel counts, the action bounds and the target, and changes a
setting only where its task differs (each such key with a comment saying why).
The options are grouped by the mechanism they belong to, one model each:
``perception``, ``bootstrap``, ``abduction``, ``decision``, ``generalization``,
``decomposition``, ``damping``, ``attention`` and ``pruning``.  An older configuration that a
scenario still wants is a named, versioned preset (``preset: plane-v1``): its
values replace the defaults, and the block's own keys go on top.

Every threshold on Δgoodness is dimensionless: in units of the running mean
|Δgoodness| of the level it applies to, because the learner does not know the
units of its goal (metres, radians, or anything else).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Any, ClassVar, Literal

import pydantic
from pydantic import Field

from astrobaby.cosim.params import Params, merged

from .decomposition_params import DampingParams, DecompositionParams, Fraction, PosInt
from .presets import MOVED, PRESETS

__all__ = ["ActionParams", "PerceptionParams", "BootstrapParams", "AbductionParams", "DecisionParams", "PRESETS"]
__all__ += ["GeneralizationParams", "DecompositionParams", "DampingParams", "AttentionParams", "PruningParams"]
__all__ += ["LearnerParams"]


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


class PerceptionParams(Params):
    """How percepts become situations: quanta, the time lag, nested resolutions (controller/perception.py)."""

    bins: Annotated[float, Field(gt=0)] = Field(
        1.0,
        description="Quanta per standard deviation of a percept channel: a channel's quantum is its spread over "
        "the calibration steps divided by ``bins`` (the first level's spatial resolution). Assumes the "
        "bootstrap's random signal moves each channel over a range like the one that matters.",
    )
    lag: PosInt = Field(
        1, description="Steps: the context is the percept this many steps ago (the time part of the resolution)."
    )
    context_change: bool = Field(
        True,
        description="The context enters a situation as the change ``percept - context`` over the lag, on quanta "
        "calibrated from the change's own spread (its standard deviation without the values beyond 5 robust "
        "standard deviations of the median: the jumps of a channel that wraps round or resets), instead of as the "
        "old percept on the percept's quanta.",
    )
    calibration_steps: PosInt = Field(
        100,
        description="Steps whose percepts set the quanta; until they are over the learner gives the bootstrap's "
        "random signal and learns nothing (the ``random-policy`` component type gives that signal for ever).",
    )
    scales: Annotated[int, Field(ge=1, le=8)] = Field(
        4,
        description="Nested resolutions of the situation search: a cell at scale k is 2^k finest cells wide per "
        "channel; a search descends from the coarsest to the finest.",
    )
    min_depth: Annotated[int, Field(ge=0)] = Field(
        2,
        description="Coarsest scale (0 = the coarsest) whose cells may answer a situation search; below "
        "``scales`` (2 of 4: answers come from the two finest scales).",
    )
    refine: Annotated[float, Field(ge=1)] = Field(
        4.0,
        description="A new finer level's spatial resolution relative to its parent's (its quanta are divided by this).",
    )

    @pydantic.model_validator(mode="after")
    def _depth(self) -> PerceptionParams:
        if self.min_depth >= self.scales:
            raise ValueError(f"min_depth must be < scales ({self.scales})")
        return self


class BootstrapParams(Params):
    """The bootstrap: the random signal a robot that knows nothing gives its actuators (controller/decision.py)."""

    hold: PosInt = Field(1, description="Steps each command of the bootstrap's random signal is held.")
    explore: Literal["all", "one", "doublet"] = Field(
        "all",
        description="The bootstrap's random signal: ``all``, a random command to every channel; ``one``, to one "
        "channel at a time, the others at mid-range; ``doublet``, as ``one``, then its mirror about "
        "mid-range, so that it sums to nothing (``one`` and ``doublet`` assume the mid-range command "
        "is a rest command).",
    )
    per_level: bool = Field(
        True,
        description="Each acting level gives the bootstrap's random signal to its own channels where it has no "
        'rule, also where a coarser plan is met (the finer level "starts again to give random '
        'commands", Sec. III).',
    )


class AbductionParams(Params):
    """Baby schemata: made from the random moves that changed goodness, and refined (controller/abduction.py)."""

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


class DecisionParams(Params):
    """The typical command of a situation: the decision policy's statistics (controller/typical.py)."""

    min_evidence: PosInt = Field(
        2,
        description="Experiences of a command level in a situation cell before that cell can name the channel's "
        "typical command (at least two command levels must have them).",
    )
    significance: Annotated[float, Field(ge=0)] = Field(
        1.0,
        description="Standard errors by which a typical command's mean Δgoodness must beat the channel's pooled "
        "mean in its cell (0: no such test).",
    )
    typical_desired: float | None = Field(
        0.0,
        description="Mean Δgoodness a typical command needs, in the level's units (0: the best command that "
        "improves at all; null: ``abduction.desired``).",
    )


class GeneralizationParams(Params):
    """The correlation engine: from the good and bad baby schemata to a plan (controller/generalization.py)."""

    random_moves: Annotated[int, Field(ge=0)] = Field(
        0, description="Steps before the correlation engine first runs (the paper's case 2: 1000 random moves first)."
    )
    every: PosInt = Field(
        100,
        description="Steps between runs of the correlation engine (and, with ``attention.focus``, of the choice "
        "of each level's channels).",
    )
    min_schemata: PosInt = Field(
        3000,
        description="Live baby schemata the actuator level needs before the correlation engine looks at them "
        "(3000: a steadier c than 600 where two features are found).",
    )
    fuzzy: Annotated[float, Field(gt=0)] = Field(
        0.7,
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
        0.5,
        description="Score margin (fraction of the good schemata inside the band minus fraction of the bad): "
        "every single channel within it of the best channel's score is kept; a compound feature (a "
        "delta or a pair) only when it beats every channel by it.",
    )
    peak_window: Annotated[float, Field(gt=0)] | None = Field(
        1.5,
        description="A found feature's c is where the schemata's goodness peaks: the vertex of a least-squares "
        "parabola of every schema's mean Δgoodness on the feature, over the schemata within this many of the "
        "feature's standard deviations (over all schemata) of the good schemata's mean. The good schemata's "
        "mean stays where the parabola opens upward or its vertex lies outside the band (null: c is always "
        "that mean, the paper's equal-weight averaging). Assumes only that the goodness has one top along "
        "the feature inside the window.",
    )
    max_levels: Annotated[int, Field(ge=1)] = Field(
        2,
        description="Depth of the plan hierarchy: the correlation engine makes a new plan from the baby schemata "
        "while there are fewer than ``max_levels - 1`` plans (2: one generalization; 1: none).",
    )
    judge_after: PosInt | None = Field(
        None,
        description="Episodes after a plan is made when it is judged, once (controller/verdict.py): the mean over "
        "the last ``judge_window`` of them of the paper's learning-curve value (the creator's cost at an "
        "episode's first step over the episode's steps) against that of the episodes without a plan; at most "
        "``judge_margin`` above, the plan is dropped and the next generalization waits for twice as many live "
        "baby schemata (the paper's case 1, which generalizes from 100 schemata: 30). Assumes episodes (a reset "
        "notifies the learner), and that a plan of use shows within them: a slow one is dropped too (null, the "
        "default: never judged).",
    )
    judge_window: PosInt = Field(10, description="Episodes of the plan's judgement (``judge_after``) averaged.")
    judge_margin: Annotated[float, Field(ge=0)] = Field(
        0.25,
        description="The gain of the learning-curve value over the episodes without a plan (a fraction of it) "
        "that a plan must show when judged (``judge_after``).",
    )

    @pydantic.model_validator(mode="after")
    def _judged(self) -> GeneralizationParams:
        if self.judge_after is not None and self.judge_window > self.judge_after:
            raise ValueError(f"judge_window must be <= judge_after ({self.judge_after})")
        return self


class AttentionParams(Params):
    """Which channels each level commands (controller/attention.py)."""

    focus: Fraction | None = Field(
        0.5,
        description="Each level commands only the channels whose relevance (a z-score of how much the command "
        "explains Δgoodness) is at least this share of its most relevant channel's (null: every "
        "channel it has a typical command for).",
    )
    explored: bool = Field(
        True,
        description="Relevance judged only from the experiences whose command was the random signal; a level's "
        "channels are set once its best z-score reaches 3, and a new level judges the last ``trials`` "
        "steps at once. Needs ``focus``.",
    )
    trials: PosInt = Field(
        5000, description="With ``explored``: the recent steps kept, and replayed to judge a new level's relevance."
    )
    progress_window: PosInt | None = Field(
        10,
        description="Episodes per window of the review of each sub-goal level (controller/progress.py): a level whose "
        "goal was met in a share of its steps, averaged over its last window, at most ``progress_margin`` above "
        "the window before makes no progress, and the commanded channel least relevant to its level (beyond "
        "each level's most relevant one) is taken from that level for good (null: no review). Needs ``focus``.",
    )
    progress_margin: float = Field(
        0.05, description="The gain in the share of steps with the goal met, window to window, that counts as progress."
    )

    @pydantic.model_validator(mode="after")
    def _explored(self) -> AttentionParams:
        if self.focus is None and self.explored:
            if "explored" in self.model_fields_set:
                raise ValueError("explored needs focus (it says how the channels a level commands are judged)")
            return self.model_copy(update={"explored": False})
        return self


class PruningParams(Params):
    """Bayes-estimator pruning and promotion of schemata (controller/pruning.py)."""

    bayes: bool = Field(
        True,
        description="Kill schemata whose Bayes estimate of success, (successes + 1) / (uses + 2), is below "
        "``kill_threshold`` (the paper's case 3): a killed schema's commands are no longer typical in its "
        "situation, and it leaves later generalizations; promotion happens either way.",
    )
    kill_threshold: Fraction = Field(
        0.35,
        description="With ``bayes``: the Bayes estimate of success below which a schema with ``min_trials`` uses "
        "is killed.",
    )
    promote: Fraction = Field(
        0.7, description="The Bayes estimate of success at or above which a baby schema is promoted."
    )
    min_trials: PosInt = Field(5, description="Uses of a schema before it is judged (killed or promoted).")


class LearnerParams(Params):
    """Parameters of the multiresolutional schema learner (see the module docstrings of controller/).

    Each field's ``description`` is documentation (docs/learner.md's option reference is generated from them).
    """

    #: learner v1's flat names: an unknown-field error says where each went (cosim/params.py)
    moved: ClassVar[dict[str, str]] = MOVED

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
    preset: Literal["defaults-v1", "plane-v1", "space-v1"] | None = Field(
        None,
        description="A named, versioned older configuration whose values replace the defaults (the block's own "
        "keys go on top): ``defaults-v1``, learner v1's defaults (with a v1 scenario's keys regrouped, it "
        "runs as it did); ``plane-v1``, the plane's settings of 2026-12-13; ``space-v1``, the earlier 3-D "
        "settings (docs/learner.md lists their values).",
    )
    perception: PerceptionParams = Field(PerceptionParams(), description="Quanta, time lag and nested resolutions.")
    bootstrap: BootstrapParams = Field(
        BootstrapParams(), description="The random signal of a robot that knows nothing."
    )
    abduction: AbductionParams = Field(AbductionParams(), description="Baby schemata: made and refined.")
    decision: DecisionParams = Field(DecisionParams(), description="The typical command of a situation.")
    generalization: GeneralizationParams = Field(
        GeneralizationParams(), description="The correlation engine that turns baby schemata into a plan."
    )
    decomposition: DecompositionParams = Field(
        DecompositionParams(), description="A plan's features as goals of finer levels, and how they are pursued."
    )
    damping: DampingParams = Field(
        DampingParams(), description="Stage 3: a bang-bang level's objective as the goal of a new, finer level."
    )
    attention: AttentionParams = Field(AttentionParams(), description="Which channels each level commands.")
    pruning: PruningParams = Field(PruningParams(), description="Bayes-estimator pruning and promotion of schemata.")
    # the run: set by the master (run_dir, resume, seed) or by astrobaby export controller (frozen)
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

    @pydantic.model_validator(mode="before")
    @classmethod
    def _preset(cls, data: Any) -> Any:
        if isinstance(data, Mapping) and isinstance(data.get("preset"), str) and data["preset"] in PRESETS:
            return merged(PRESETS[data["preset"]], data)
        return data

    @pydantic.model_validator(mode="after")
    def _bounds(self) -> LearnerParams:
        for name in ("low", "high"):
            v = getattr(self.action, name)
            if isinstance(v, list) and len(v) != self.action_size:
                raise ValueError(f"action.{name}: {len(v)} values for action_size {self.action_size}")
        return self
