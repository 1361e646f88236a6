"""Stage 3: a bang-bang level's objective as the goal of a new level (Sec. III).

"If the control objectives of the bang-bang control are considered to be a new goal, the next (the
highest) resolution level is formed where the system learns how to provide the oscillation free
motion."  A sub-goal's level ("make f = c") that brings f into its band by bang-bang commands
leaves f swinging inside the band: there no command improves its goal (its cost is least at c), so
the bootstrap's random signal acts (in the default scenario, seed 1, late in the run: half of the
sub-goal levels' decisions).  Its objective -- f brought to c without swinging through it -- becomes the goal
"make f = c and df = 0" of a new level, at the chain's end (df: f's change over the lag, in f's units;
both bands the met fraction of the bang-bang level's band, ``decomposition.met_fraction``).  Within
that band, on the bang-bang level's channels, the new level acts where the bang-bang level knows no
rule; it learns from every experience, as every level does, and where it knows no rule either the
bootstrap's random signal acts, as doublets (``damping.doublets``,
:mod:`~astrobaby.controller.doublets`: a random command and its mirror at the next step, so that
exploring there sets nothing swinging).  Its situations are the bang-bang level's cells: what is
finer is its goal.  It starts from the recent steps (``attention.trials``, kept until every level
that can have a stage-3 level has one): each judged by its goal as if it had been there, into its
statistics -- "by trial and error, the space robot learns the function of its actuators" (Sec. I),
without redoing the trials -- so that it knows rules from the step it forms.

The two bands are one: a change over the lag as large as the band weighs as much as being the band
off c.  With df's band the change's quantum (about a seventeenth of f's band in the default scenario)
the level learned to stop f wherever it was, away from c; acting in the whole of the bang-bang
level's band, it fought that level's pull towards c there (docs/notebook.md, 2026-12-25).

When: once no more goals can be passed (``generalization.max_levels``), at each run of the
correlation engine, a sub-goal's level whose last ``damping.decisions`` rule commands were at a
bound of the action set in at least ``damping.saturated`` of the cases (its control is bang-bang;
:meth:`Decision._tally <astrobaby.controller.decision.Decision>` counts them) gets its stage-3
level.  Only a goal on one percept channel is passed on (the change of a compound feature is not
a feature of the correlation engine's).  The commands are counted where sub-goals are pursued by
levels of their own (``decomposition.mode`` ``string`` or ``parallel``), so only there does a
stage-3 level form -- and act.
"""

from __future__ import annotations

from .decision import sub_goal_levels

__all__ = ["Damping", "dampable"]


def dampable(level) -> bool:
    """A sub-goal's level whose goal can be passed on to a stage-3 level: one percept channel (the change of
    a compound feature is not a feature of the correlation engine's)."""
    f = level.goal.features
    return len(f) == 1 and f[0].kind == "channel"


class Damping:
    """Forms stage 3's levels (see the module docstring) with a learner's ``damping`` settings."""

    def __init__(self, params):
        self.p = params

    def __call__(self, chain) -> None:
        """Judge every sub-goal level's control once it has ``decisions`` rule commands counted; give
        each bang-bang one its stage-3 level (:meth:`Chain.damp`)."""
        if not self.p.form or chain.growing:
            return
        for lv in sub_goal_levels(chain.levels):
            rules, at_bound = lv.bangbang
            if lv.hold is not None or rules < self.p.decisions:
                continue
            lv.bangbang = [0, 0]
            if dampable(lv) and at_bound >= self.p.saturated * rules:
                chain.damp(lv, at_bound / rules)
