"""Stage 3's exploration: the random signal as doublets within a bang-bang level's band.

Within a bang-bang level's band (the met fraction of it where its stage-3 level acts,
:mod:`~astrobaby.controller.damping`), where neither level knows a rule, the bootstrap's random
signal acts.  There no command improves either goal, so it acts often; and a random command held
there sets the level's percept swinging through its target again (the chatter stage 3 is to remove).
With ``damping.doublets`` each channel's random command there is a doublet: a random command, and
at the next step its mirror about mid-range, so that what it explores there sums to nothing (as
``bootstrap.explore: doublet`` does for the whole bootstrap; like it, this assumes the mid-range
command is a rest command and the action set's grid symmetric about it).  The levels still learn
from every command of it, at a bound and between.
"""

from __future__ import annotations

__all__ = ["Doublets"]


class Doublets:
    """Per actuator channel, the doublet under way (see the module docstring).

    A doublet's second half is given at the very next step only: one that the next step does not
    continue (a rule acted there, or the percept left the band) is forgotten, and so is every one at a
    new episode -- so a run cut at an episode's end keeps none.

    Parameters
    ----------
    grid : list of lists of float
        Per channel, the values a command can take (the action set), ascending.
    """

    def __init__(self, grid: list[list[float]]):
        self._grid = grid
        self.restart()

    def restart(self) -> None:
        """A new episode: no doublet under way."""
        m = len(self._grid)
        self._open: list[int | None] = [None] * m  # per channel, the column of a first half given last step
        self._given = [False] * m  # ... and whether this step gave one of either half

    def begin(self) -> None:
        """A new step: the doublets that the last step did not continue are forgotten."""
        self._open = [c if given else None for c, given in zip(self._open, self._given)]
        self._given = [False] * len(self._grid)

    def __call__(self, channel: int, value: float) -> float:
        """Channel ``channel``'s command: the mirror of the first half it was given at the last step,
        else ``value`` (the random signal's, a value of the grid) as a new doublet's first half."""
        row, first = self._grid[channel], self._open[channel]
        if first is None:
            column = row.index(value)
            self._open[channel] = column
        else:
            column = len(row) - 1 - first
            self._open[channel] = None
        self._given[channel] = True
        return row[column]
