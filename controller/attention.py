"""Attention: which actuator channels each level commands.

Once the goal is passed, each level commands the channels that matter most to its goal: those whose
relevance (:meth:`~astrobaby.controller.typical.TypicalActions.relevance`, a z-score of how much
a channel's command changes the level's Δgoodness) is at least ``attention.focus`` of the most
relevant one's.  With ``attention.explored`` the relevance is read from the random signal's
experiences only, and a level's channels are set once its best z-score reaches
:data:`Attention.FOCUS_Z`; with ``decomposition.mode`` ``parallel`` the channel most relevant to a
sub-goal level is its own, a plan's level choosing among the others (it gets what that channel does
through its sub-goal), and a channel wanted by several levels goes to the one for which it is most
relevant relative to that level's best channel (the levels act at once, so a channel can
serve one of them only).  A channel taken from a level for
good (``Level.excluded``, :mod:`~astrobaby.controller.progress`) is not given back to it.  Each change
of the channels a level commands is a ``channels chosen`` event, with the relevance it was chosen by
(an empty list: the level commands nothing until the attention gives it a channel again).
"""

from __future__ import annotations

import numpy as np

from .events import Events
from .levels import Level

__all__ = ["Attention"]


class Attention:
    """Sets ``Level.commands`` of every level of a chain (see the module docstring)."""

    #: with ``attention.explored``, a level's channels are chosen once the most relevant one's z-score
    #: is this high
    FOCUS_Z = 3.0

    def __init__(self, focus: float | None, explored: bool, parallel: bool, events: Events | None = None):
        self.focus, self.explored, self.parallel, self.events = focus, explored, parallel, events

    @property
    def on(self) -> bool:
        return self.focus is not None

    def __call__(self, chain: list[Level]) -> None:
        if self.focus is None or len(chain) <= 1:
            return
        share, z_of = {}, {}
        before = [None if lv.commands is None else lv.commands.tolist() for lv in chain]
        for lv in chain:
            if lv.within is not None:  # stage 3's levels command their bang-bang level's channels
                continue
            z = lv.typical.relevance(explored=self.explored)
            if lv.excluded is not None:  # taken from it when a level made no progress: never given back
                z = np.where(lv.excluded, -np.inf, z)
            z_of[lv.id] = z
            top = z.max()
            if self.explored and top < self.FOCUS_Z:
                continue  # no clear evidence yet (or just resumed): keep what it commands
            lv.commands = (z >= self.focus * top) & (z > 0) if top > 0 else np.zeros(len(z), dtype=bool)
            if top > 0:
                share[lv.id] = z / top
        if self.parallel and len(share) > 1:
            self._sub_goals_first(chain, share, z_of)
        if self.parallel and len(share) > 1:  # a channel wanted by several levels: the one it matters most to
            subs = [lv for lv in chain if lv.id in share]
            owner = np.argmax(np.array([share[lv.id] for lv in subs]), axis=0)
            for i, lv in enumerate(subs):
                lv.commands = lv.commands & (owner == i)
        if self.events is not None:
            for lv, was in zip(chain, before):
                if lv.commands is not None and lv.commands.tolist() != was:
                    channels = np.flatnonzero(lv.commands).tolist()
                    z = [round(v, 3) if np.isfinite(v) else None for v in z_of[lv.id].tolist()]  # None: excluded
                    self.events("channels chosen", lv.id, None, channels=channels, relevance=z)

    def _sub_goals_first(self, chain: list[Level], share: dict, z_of: dict) -> None:
        """The channel that matters most to a sub-goal level is its own; a plan's level chooses among
        the others.

        A plan's level passed its features to its sub-goal levels as goals ("make f = c"), and what a
        sub-goal's own channel does to the plan's goal, it does through that feature: the sub-goal is
        how the plan's level gets it (Sec. II-B(2)(c), task decomposition).  So a plan's level takes the
        channels that matter most to it among those that are no sub-goal level's most relevant one;
        the rest are shared out as before."""
        taken = None
        for lv in chain:
            if lv.id in share and lv.plan is None and lv.goal.features and lv.commands.any():
                best = np.zeros(len(lv.commands), dtype=bool)
                best[np.argmax(np.where(lv.commands, z_of[lv.id], -np.inf))] = True
                taken = best if taken is None else taken | best
        if taken is None:
            return
        for lv in chain:
            if lv.id in share and lv.plan is not None:
                z = np.where(taken, -np.inf, z_of[lv.id])
                top = z.max()
                lv.commands = (z >= self.focus * top) & (z > 0) if top > 0 else np.zeros(len(z), dtype=bool)
                share[lv.id] = z / top if top > 0 else np.full(len(z), -np.inf)
