"""Perception: percepts quantized at a resolution, with their context.

Sec. II-B(2): a level of resolution i views the sensors through a vector
ρ_i "which contains the minimum distinguishable discrete of a spatial
dimension or time in the i-th level".  Here ρ_i is a quantum per percept
channel (space) and a lag in steps (time):

* the *percept* π_i is "a set of information delivered from the sensors",
  quantized: ``floor(x / quantum)``;
* the *context* κ_i is "a set of information delivered from the sensors at
  time t − ρ_i": the percept ``perception.lag`` steps ago, quantized the same way
  (with ``perception.context_change``, the change over the lag, on quanta of its own).

The learner knows nothing of its channels, not even their scale: the quantum
of each channel is calibrated from its own spread during the first
``perception.calibration_steps`` steps (the random moves of the bootstrap) and
then frozen, ``quantum = std / bins`` (``perception.bins``); a change's (``perception.context_change``)
standard deviation leaves out the rare jumps of a channel that wraps round or resets
(:class:`Calibration`).

Nested resolutions (Sec. II-B(2)(a), search time): coarser cells are exact
unions of finer ones -- the cell at scale ``2^k`` is ``floor(key / 2^k)`` of
the finest key -- so a search can go coarse to fine (:mod:`astrobaby.controller.situations`).
"""

from __future__ import annotations

from collections import deque
from math import floor

import numpy as np

__all__ = ["Calibration", "Perception"]


class Calibration:
    """Running mean and variance of each channel (Welford), frozen into quanta; with ``robust``, the
    values are kept, so that a few jumps far out of the rest can be left out of the spread."""

    #: a value further than this many robust standard deviations from the median is a jump
    JUMP = 5.0

    def __init__(self, n: int, robust: bool = False):
        self.n = 0
        self.mean = np.zeros(n)
        self.m2 = np.zeros(n)
        self._values: list[np.ndarray] | None = [] if robust else None

    def add(self, x: np.ndarray) -> None:
        self.n += 1
        d = x - self.mean
        self.mean += d / self.n
        self.m2 += d * (x - self.mean)
        if self._values is not None:
            self._values.append(np.array(x, dtype=float))

    def quanta(self, bins: float) -> np.ndarray:
        """``spread / bins`` per channel; a channel that never moved gets quantum 1.

        The spread is the standard deviation.  With ``robust``, that of the values within
        :attr:`JUMP` robust standard deviations (1.4826 times the median absolute deviation) of the
        median: a channel that wraps round jumps by its whole range, and one such jump in 100 steps
        makes a standard deviation of 0.63 out of changes of a few hundredths.  A channel with no
        such jump keeps its standard deviation."""
        spread = np.sqrt(self.m2 / max(self.n - 1, 1))
        if self._values and self.n >= 2:
            x = np.array(self._values)
            centre = np.median(x, axis=0)
            scale = 1.482602218505602 * np.median(np.abs(x - centre), axis=0)
            for ch in range(x.shape[1]):
                kept = x[np.abs(x[:, ch] - centre[ch]) <= self.JUMP * scale[ch], ch]
                if scale[ch] > 1e-12 and 2 <= len(kept) < len(x):
                    spread[ch] = kept.std(ddof=1)
        return np.where(spread > 1e-12, spread / bins, 1.0)


class Perception:
    """Quantizes percepts and keeps the context (the percept ``lag`` steps ago).

    Parameters
    ----------
    n : int
        Number of percept channels.
    bins : float
        Quanta per standard deviation of a channel (the finest resolution; ``perception.bins``).
    lag : int
        Time part of the resolution: the context is the percept this many steps ago
        (``perception.lag``).
    calibration_steps : int
        Steps whose percepts set the quanta (``perception.calibration_steps``).
    change : bool
        The context enters a situation as the change ``percept − context``, quantized by the
        change's own calibrated spread, instead of as the old percept on the percept's quanta
        (the same information; the change gets a resolution of its own;
        ``perception.context_change``).
    """

    def __init__(self, n: int, bins: float, lag: int, calibration_steps: int, change: bool = False):
        self.n = n
        self.change = change
        self.change_calibration = Calibration(n, robust=True)  # a jump (a wrap, a reset) is not a change's spread
        self.change_quanta: np.ndarray | None = None
        self.bins = bins
        self.lag = lag
        self.calibration_steps = calibration_steps
        self.calibration = Calibration(n)
        self.quanta: np.ndarray | None = None
        self.history: deque[np.ndarray] = deque(maxlen=lag + 1)
        self._quanta: dict = {}  # (channels, fine) -> (channel indices, quanta, change quanta) as floats
        #: this step's percept and context (perception's own arrays, never changed), the cells asked for
        #: them by (channels, fine), and their values as plain floats; and the step before's (its experience
        #: is learned from now): known by identity, with no bytes compared
        self._now: tuple = (None, None, {}, None, None)
        self._before: tuple = self._now

    def load(self, quanta: np.ndarray | None, change_quanta: np.ndarray | None) -> None:
        """The quanta of a knowledge base (those it has)."""
        if quanta is not None:
            self.quanta = quanta
        if change_quanta is not None:
            self.change_quanta = change_quanta
        self._forget()

    def _forget(self) -> None:
        """New quanta: the divisors and the cells computed with the old ones are forgotten."""
        self._quanta.clear()
        self._now = self._before = (None, None, {}, None, None)

    @property
    def calibrated(self) -> bool:
        return self.quanta is not None

    def observe(self, percept: np.ndarray) -> None:
        """Take in this step's percept (calibrating until the quanta are frozen)."""
        x = np.asarray(percept, dtype=float)
        self.history.append(x.copy())
        context = self.context
        self._before = self._now
        self._now = (self.history[-1], context, {}, x.tolist(), None if context is None else context.tolist())
        if self.quanta is None:
            self.calibration.add(x)
            if self.change and len(self.history) > self.lag:
                self.change_calibration.add(x - self.history[0])
            if self.calibration.n >= self.calibration_steps:
                self.quanta = self.calibration.quanta(self.bins)
                self.change_quanta = self.change_calibration.quanta(self.bins)
                self._forget()

    def restart(self) -> None:
        """Forget the context (a new episode: no situation spans the reset)."""
        self.history.clear()

    @property
    def percept(self) -> np.ndarray:
        return self.history[-1]

    @property
    def context(self) -> np.ndarray | None:
        """The percept ``lag`` steps ago, None until there is one."""
        return self.history[0] if len(self.history) > self.lag else None

    def key(
        self, percept: np.ndarray, context: np.ndarray, channels: tuple[int, ...] | None = None, fine: float = 1.0
    ) -> tuple[int, ...]:
        """The finest situation cell: quantized percept followed by quantized context.

        ``channels``: the channels a level attends to (all when None) -- a level
        whose goal is "make f = c" perceives its situations through the
        channels of f.  ``fine``: the level's resolution relative to the
        calibrated one (a finer level divides the quanta by it).
        """
        now = self._now
        if percept is not now[0] or context is not now[1]:
            now = self._before
        if percept is now[0] and context is now[1]:  # this step's percept or the last one's: its own arrays
            cells = now[2]
            known = cells.get((channels, fine))
            if known is None:
                known = cells[channels, fine] = self._cells(now[3], now[4], channels, fine)
            return known
        return self._cells(percept.tolist(), context.tolist(), channels, fine)  # other arrays (a trial replayed)

    def _cells(self, x: list[float], k: list[float], channels: tuple[int, ...] | None, fine: float):
        """:meth:`key` of percept ``x`` and context ``k`` (plain floats: the same IEEE arithmetic as
        NumPy's, faster), computed."""
        quanta = self._quanta.get((channels, fine))
        if quanta is None:  # the divisors of this level's channels at its resolution, once
            q = self.quanta / fine
            qc = self.change_quanta / fine if self.change else q
            idx = range(self.n) if channels is None else list(channels)
            quanta = self._quanta[channels, fine] = (list(idx), [float(q[i]) for i in idx], [float(qc[i]) for i in idx])
        idx, q, qc = quanta
        if self.change:
            cells = [floor(x[i] / a) for i, a in zip(idx, q)] + [floor((x[i] - k[i]) / a) for i, a in zip(idx, qc)]
        else:
            cells = [floor(x[i] / a) for i, a in zip(idx, q)] + [floor(k[i] / a) for i, a in zip(idx, qc)]
        return tuple(cells)
