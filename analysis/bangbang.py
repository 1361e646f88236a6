"""Bang-bang characterisation of an attitude axis: saturation, switching, chatter.

Over a set of rows of a :class:`~astrobaby.analysis.traces.Trace` (late episodes, or a
window of steps):

* ``saturated``: the fraction of the attitude level's non-zero commands that
  sit at the channel's bound (the paper's stage 2: "bang-bang control");
  ``saturated_all``: the same over every non-zero command on the channel;
* ``random_share``: the fraction of the rows whose command on the channel was the bootstrap's
  random signal (the learner's ``command_levels`` -1: no rule there yet); None without a learner;
* ``stage3_share``: the fraction of the rows whose command came from a stage-3 level (one made by a
  "bang-bang goal passed" event); None when the run has none.  Its commands are
  not the attitude level's: ``saturated`` is of the bang-bang levels' commands alone;
* ``switching_rate``: sign changes of the (non-zero) command per second;
* chatter of the angle error: the typical half-cycle peak ``|e|``
  (``amplitude``, rad, the median over half-cycles) and the angular frequency
  ``omega = pi / mean half-cycle duration`` (rad/s).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .traces import Trace, half_cycles

__all__ = ["Characterisation", "characterise", "attitude_levels", "stage3_levels", "attitude_commands"]


@dataclass(frozen=True)
class Characterisation:
    rows: int
    commands: int  # non-zero commands of the attitude level
    saturated: float | None
    saturated_all: float | None
    switching_rate: float | None  # 1/s
    half_cycles: int
    amplitude: float | None  # rad
    omega: float | None  # rad/s
    random_share: float | None = None  # of the rows, the random signal's commands on the channel
    stage3_share: float | None = None  # of the rows, a stage-3 level's commands on the channel

    @property
    def period(self) -> float | None:
        return None if self.omega is None else 2 * np.pi / self.omega

    def table(self) -> dict:
        return {
            "rows": self.rows,
            "attitude commands (non-zero)": self.commands,
            "saturated fraction": self.saturated,
            "saturated fraction, all commands": self.saturated_all,
            "switching rate (1/s)": self.switching_rate,
            "half-cycles": self.half_cycles,
            "chatter amplitude (rad)": self.amplitude,
            "chatter frequency (rad/s)": self.omega,
            "chatter period (s)": self.period,
            "random signal's share": self.random_share,
            "stage-3 level's share": self.stage3_share,
        }


def _levels_of(events: list[dict] | None, kind: str) -> set[int]:
    return {int(e["level"]) for e in events or () if e["kind"] == kind and e["level"] is not None}


def attitude_levels(events: list[dict] | None) -> set[int]:
    """The learner's levels that pursue a goal passed by a plan ("goal passed" events): the attitude
    levels whose control is, by stage 2, bang-bang.  Stage 3's levels are apart (:func:`stage3_levels`)."""
    return _levels_of(events, "goal passed")


def stage3_levels(events: list[dict] | None) -> set[int]:
    """The levels stage 3 made ("bang-bang goal passed" events): their commands damp inside a bang-bang
    level's band, and need not be at a bound."""
    return _levels_of(events, "bang-bang goal passed")


def attitude_commands(trace: Trace, levels: set[int], rows: np.ndarray) -> np.ndarray:
    """Of ``rows`` (a boolean mask), those with a non-zero command of an attitude level.

    Without a learner (``trace.level`` all NaN) every non-zero command counts.
    """
    nonzero = rows & np.isfinite(trace.u) & (np.abs(trace.u) > 1e-9)
    if np.all(np.isnan(trace.level)):
        return nonzero
    return nonzero & np.isin(trace.level, list(levels))


def _fraction(x: np.ndarray) -> float | None:
    return float(np.mean(x)) if x.size else None


def characterise(trace: Trace, levels: set[int], rows: np.ndarray, stage3: set[int] = frozenset()) -> Characterisation:
    """Characterise ``trace`` over ``rows`` (a boolean mask), see the module docstring; ``levels`` the
    attitude levels, ``stage3`` stage 3's levels (:func:`stage3_levels`)."""
    bound = trace.axis.bound * (1 - 1e-6)
    att = attitude_commands(trace, levels, rows)
    every = rows & np.isfinite(trace.u) & (np.abs(trace.u) > 1e-9)
    u = np.where(every, trace.u, 0.0)
    switches, duration = 0, 0.0
    for k in np.unique(trace.episode[rows]):
        seq = u[rows & (trace.episode == k)]
        signs = np.sign(seq[seq != 0])
        switches += int(np.sum(signs[1:] != signs[:-1]))
        duration += np.count_nonzero(rows & (trace.episode == k)) * trace.dt
    peaks, durations, _ = half_cycles(trace.e[rows], trace.episode[rows], trace.dt)
    known = rows & np.isfinite(trace.level)
    return Characterisation(
        rows=int(np.count_nonzero(rows)),
        commands=int(np.count_nonzero(att)),
        saturated=_fraction(np.abs(trace.u[att]) >= bound),
        saturated_all=_fraction(np.abs(trace.u[every]) >= bound),
        switching_rate=switches / duration if duration > 0 else None,
        half_cycles=int(peaks.size),
        amplitude=float(np.median(peaks)) if peaks.size else None,
        omega=float(np.pi / np.mean(durations)) if durations.size else None,
        random_share=_fraction(trace.level[known] < 0),
        stage3_share=_fraction(np.isin(trace.level[known], list(stage3))) if stage3 else None,
    )
