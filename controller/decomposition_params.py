"""Parameters of task decomposition: how a plan's features become goals of finer levels
(``decomposition``), and stage 3, a bang-bang level's objective passed on as the goal of a new,
finer level (``damping``).  Part of :mod:`~astrobaby.controller.parameters`, which groups every
model of the ``schema-learner``'s options."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from astrobaby.cosim.params import Params

__all__ = ["DecompositionParams", "DampingParams", "PosInt", "Fraction"]

PosInt = Annotated[int, Field(gt=0)]
Fraction = Annotated[float, Field(gt=0, le=1)]


class DecompositionParams(Params):
    """How a plan's features become goals of finer levels, and how they are pursued (controller/decision.py,
    controller/chain.py).  ``pursue_met``, ``others`` and ``met_fraction`` apply to the modes ``string`` and
    ``parallel``."""

    mode: Literal["goal", "string", "parallel"] = Field(
        "parallel",
        description='``goal``: the plan is one goal "make f = c" of the next finer level; ``string``: one '
        "sub-goal per feature, pursued one at a time in order, each by its own level; ``parallel``: "
        "every sub-goal pursued at once, each by its level on the channels that matter most to it (a "
        "channel wanted by several levels goes to the one it matters most to, relative to that level's "
        "most relevant channel, and a sub-goal level's most relevant channel is its own); the plan's "
        "level acts once all are met.",
    )
    met_fraction: Fraction = Field(
        0.2,
        description="A sub-goal counts as met within this fraction of its band (the plan's level acts only once "
        "its sub-goals are met: 0.2, it acts only within a fifth of its bands).",
    )
    pursue_met: bool = Field(
        True,
        description="A sub-goal's level keeps commanding its channels where the sub-goal is met (at its own, "
        "finer resolution |f - c| is not 0 there); the plan's level fills the others.",
    )
    others: Literal["random", "quiet", "mid"] = Field(
        "mid",
        description="While a sub-goal is pursued, the channels its level does not command take: ``random``, the "
        "bootstrap's random signal; ``quiet``, the command that disturbed the coarser goal least, as "
        "learned (its smallest mean squared Δgoodness); ``mid``, the mid-range command. ``mid`` "
        "assumes that the mid-range command is a rest command, one that moves nothing: true of an "
        "actuator symmetric about 0, not of a one-way actuator whose mid-range is half its output "
        "(use ``quiet``, or bounds that put its rest at mid-range).",
    )
    refine_goals: bool = Field(
        True,
        description="A passed goal's c follows its plan's c, which is refined by averaging over the good "
        "experiences with every feature within ``met_fraction`` of its band.",
    )
    anticipation: Annotated[float, Field(ge=0)] = Field(
        6.0,
        description='Lags ahead a passed goal\'s value ("make f = c") is judged, extrapolated from its change '
        "over the lag: v + h (v - v_lag); damps the commands.",
    )
    goal_anticipation: Annotated[float, Field(ge=0)] | None = Field(
        None,
        description="Lags ahead the creator's goal is judged (null: 0, ``anticipation`` once it passes its target).",
    )

    @property
    def sequence(self) -> bool:
        """Sub-goals, one per feature (``string`` or ``parallel``), rather than one goal."""
        return self.mode != "goal"


class DampingParams(Params):
    """Stage 3 (Sec. III: "If the control objectives of the bang-bang control are considered to be a new
    goal, the next (the highest) resolution level is formed where the system learns how to provide the
    oscillation free motion"; controller/damping.py).  Once no more goals can be passed and a sub-goal's
    level ("make f = c", f a percept channel) commands bang-bang -- its rules' commands at a bound of
    the action set -- a new level gets the goal "make f = c and df = 0" (df: f's change over the lag; both
    bands ``decomposition.met_fraction`` of the bang-bang level's): within that fraction of the bang-bang
    level's band, on its channels, it acts where that level knows no rule (there the bootstrap's random
    signal acted).  Needs ``decomposition.mode`` ``string`` or ``parallel``.  Off by default: on the
    default scenario's seeds 1-20 it forms on 18 and cuts the overshoot by 1.8x and the chatter by 2.0x, on the
    acceptance seeds 101-120 by 1.9x and 1.6x only (docs/experiments.md)."""

    form: bool = Field(False, description="Form stage 3's levels (false: the chain ends with stage 2's levels).")
    saturated: Fraction = Field(
        0.9,
        description="Fraction of a sub-goal level's rule commands (on the channels it commands) at a bound of the "
        "action set over ``decisions`` of them: the level's control counts as bang-bang, and its "
        "objective is passed on.",
    )
    doublets: bool = Field(
        True,
        description="Within a bang-bang level's band where its stage-3 level acts, where neither knows a rule: "
        "the bootstrap's random signal on its channels as doublets, a random command and at the next step "
        "its mirror about mid-range, so that exploring there sets nothing swinging (assumes the mid-range "
        "command is a rest command, as ``bootstrap.explore: doublet``; false: the random signal as "
        "elsewhere). Seeds 1-20: the chatter drop 1.6x -> 2.0x (docs/notebook.md).",
    )
    decisions: PosInt = Field(
        2000,
        description="Rule commands of a sub-goal's level counted per judgement of ``saturated`` (the count starts "
        "over after each judgement).",
    )
