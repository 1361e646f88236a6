"""Re-evaluation: a level that makes no progress on its goal has its channels re-chosen.

Each level pursuing a passed goal ("make f = c") keeps, once it commands channels, a record of how
often its goal was met (every |f − c| within its band): per episode, the fraction of the steps it
was met.  Every episode the record is reviewed: a level whose mean over its last
``attention.progress_window`` episodes is not ``attention.progress_margin`` above its mean over the
window before makes no progress.  Then the channels are re-chosen: of the channels the sub-goal
levels command beyond each level's most relevant one, the one least relevant to the level that
commands it (relative to that level's most relevant channel, as the attention judges it) is dropped
from that level -- for good: the attention will not give it back to that level -- and every
record starts over.  The channel is then left to the other levels' attention, or, while the
sub-goals are pursued, to ``decomposition.others``.  A level's second channel can serve its own
goal while it disturbs another's: what it does to its goal the relevance sees, what it does to the
other goal only the other level's lack of progress shows.  When every level commands only its most
relevant channel there is nothing to re-choose, and nothing happens.
"""

from __future__ import annotations

import numpy as np

from .decision import sub_goal_levels
from .events import Events
from .levels import Level

__all__ = ["Progress"]


class Progress:
    """The record of each sub-goal level's progress, and the re-choice of channels (the module
    docstring).  ``window``: episodes per window (None: off, nothing is recorded); ``margin``: the
    gain in the fraction of steps met that counts as progress; ``explored``: the relevance the
    attention reads."""

    def __init__(self, window: int | None, margin: float, explored: bool, events: Events):
        self.window, self.margin, self.explored, self.events = window, margin, explored, events

    def observe(self, chain: list[Level], percept: np.ndarray, context: np.ndarray) -> None:
        """One step: each sub-goal level that commands channels counts it, and whether its goal is met."""
        if self.window is None:
            return
        for lv in sub_goal_levels(chain):
            if lv.commands is not None:
                lv.episode_steps += 1
                lv.episode_met += lv.goal.met(percept, context)

    def episode_end(self, chain: list[Level]) -> Level | None:
        """The episode's fractions into the records (and the relevance of each commanded channel,
        over its level's most relevant one, into their sums); a level without progress has the
        channels re-chosen.  Returns the level a channel was dropped from (None: none)."""
        if self.window is None:
            return None
        levels = [lv for lv in sub_goal_levels(chain) if lv.commands is not None]
        stuck = None
        w = self.window
        for lv in levels:
            if lv.episode_steps:
                lv.record.append(lv.episode_met / lv.episode_steps)
                del lv.record[: -2 * w]  # two windows are all the review reads
                lv.shares = self.shares(lv, lv.shares)
            lv.episode_steps = lv.episode_met = 0
            r = lv.record
            if stuck is None and len(r) == 2 * w and sum(r[w:]) / w - sum(r[:w]) / w < self.margin:
                stuck = lv
        if stuck is None:
            return None
        dropped = self.drop(levels)
        if dropped is None:
            return None
        owner, channel, share = dropped
        self.events(
            "channel dropped",
            owner.id,
            None,
            channel=channel,
            relevance=share,
            stuck=stuck.id,
            met=[sum(stuck.record[:w]) / w, sum(stuck.record[w:]) / w],
        )
        for lv in levels:
            lv.record.clear()
            lv.shares = None
        return owner

    def shares(self, lv: Level, total: list | None) -> list:
        """``total`` plus, per channel, its relevance over that of the level's most relevant commanded
        channel now (0 where it does not command it), and the count of episodes summed (the last
        element)."""
        on = lv.commands.tolist()
        z = lv.typical.relevance(explored=self.explored).tolist()
        top = max((v for v, c in zip(z, on) if c), default=0.0)
        now = [v / top if c and top > 0 else 0.0 for v, c in zip(z, on)] + [1.0]
        return now if total is None else [a + b for a, b in zip(total, now)]

    def drop(self, levels: list[Level]) -> tuple[Level, int, float] | None:
        """The commanded channel least relevant to its level over the episodes since the last
        re-choice (its mean relevance over the level's most relevant channel's), beyond each level's
        most relevant one, taken from that level for good: (level, channel, that mean)."""
        best = None
        for lv in levels:
            on = np.flatnonzero(lv.commands)
            if len(on) < 2 or lv.shares is None:
                continue
            mean = np.array(lv.shares[:-1]) / lv.shares[-1]
            keep = on[np.argmax(mean[on])]
            for ch in on:
                if ch != keep and (best is None or mean[ch] < best[2]):
                    best = (lv, int(ch), float(mean[ch]))
        if best is None:
            return None
        lv, ch, _ = best
        if lv.excluded is None:
            lv.excluded = np.zeros(len(lv.commands), dtype=bool)
        lv.excluded[ch] = True
        lv.commands = lv.commands & ~lv.excluded
        return best
