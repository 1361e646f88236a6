"""Per-axis traces read from ``signals.csv``: angle error, its rate, the command that followed.

The learner (or any controller ordered before the robot) reads the sensors at
``t_k`` and its command acts on the robot during ``[t_k, t_k+1]``; the recorder
writes the command at ``t_k+1``.  So with a record interval of one step, the
command decided from row ``k``'s state is the one recorded in row ``k + 1``
(:attr:`Trace.u`, :attr:`Trace.level` are shifted so that they line up with
the state they answered).  With a coarser record interval the pairing is only
approximate (the same row), and :attr:`Trace.exact` says so.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .attitude import Axis, Plant
from .runs import Run, episode_index

__all__ = ["Trace", "axis_trace", "learner_name", "half_cycles"]


@dataclass(frozen=True)
class Trace:
    """Rows of one attitude axis, all arrays of the same length.

    ``e`` angle error (rad; the beacon's angle about the axis), ``rate`` de/dt
    (rad/s, central differences within an episode, NaN across an episode reset
    or a wrap through +-pi), ``u`` the command that answered the state,
    ``level`` the learner's level that commanded the axis's channel (its ``command_levels``, else
    the step's ``acting_level``; NaN without a learner),
    ``episode`` the episode of the row (-1: none), ``step`` the step number.
    """

    axis: Axis
    time: np.ndarray
    step: np.ndarray
    e: np.ndarray
    rate: np.ndarray
    u: np.ndarray
    level: np.ndarray
    episode: np.ndarray
    dt: float
    exact: bool


def learner_name(run: Run) -> str | None:
    """The run's (first) schema-learner component, or None."""
    names = run.components_of("schema-learner")
    return names[0] if names else None


def _column(run: Run, name: str) -> np.ndarray | None:
    return None if run.signals is None else run.signals.get(name)


def _command_level(run: Run, learner: str, channel: int) -> np.ndarray | None:
    """The level that gave the plant's thrust ``channel`` its command, row by row, when the learner's
    ``command_levels`` are recorded (else None).  With ``channel_permutation`` the plant's channel j
    is the learner's ``perm[j]`` (cosim.permutation: ``out[j] = sign[j] * in[perm[j]]``)."""
    perm = ((run.summary.get("channel_permutation") or {}).get(f"{learner}.action") or {}).get("perm")
    return _column(run, f"{learner}.command_levels[{perm[channel] if perm else channel}]")


def axis_trace(run: Run, plant: Plant, axis: Axis) -> Trace | None:
    """The trace of ``axis``, or None when ``signals.csv`` lacks the angle or the thrust."""
    e = _column(run, f"{plant.name}.angles[{axis.angle}]")
    u = _column(run, f"{plant.name}.thrust[{axis.channel}]")
    if e is None or u is None or len(e) < 3:
        return None
    learner = learner_name(run)
    level = None
    if learner:
        level = _command_level(run, learner, axis.channel)
        if level is None:
            level = _column(run, f"{learner}.acting_level")
    level = np.full(len(e), np.nan) if level is None else level
    episode = episode_index(run)
    episode = np.zeros(len(e), dtype=int) if episode is None else episode
    exact = run.record_interval == 1
    if exact:  # the command recorded at k+1 answered the state of row k
        u = np.r_[u[1:], np.nan]
        level = np.r_[level[1:], np.nan]
    dt = run.step * run.record_interval
    rate = np.full(len(e), np.nan)
    de = np.diff(e)
    ok = (np.abs(de) < np.pi) & (episode[1:] == episode[:-1])
    both = ok[1:] & ok[:-1]
    rate[1:-1] = np.where(both, (e[2:] - e[:-2]) / (2 * dt), np.nan)
    step = np.arange(len(e)) * run.record_interval
    return Trace(axis, run.signals["time"], step, e, rate, u, level, episode, dt, exact)


def half_cycles(e: np.ndarray, episode: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Half-cycles of an oscillating angle error: between consecutive zero crossings.

    The first half-cycle of each episode (the initial turn, set by the start
    pose) and any that spans a wrap through +-pi are left out.

    Returns
    -------
    peaks : ndarray
        Largest |e| within each half-cycle, rad.
    durations : ndarray
        Its duration, s.
    ends : ndarray of int
        The row at which each half-cycle ends.
    """
    peaks, durations, ends = [], [], []
    for k in np.unique(episode[episode >= 0]):
        rows = np.flatnonzero(episode == k)
        x = e[rows]
        crossing = np.flatnonzero((np.sign(x[1:]) != np.sign(x[:-1])) & (np.abs(np.diff(x)) < np.pi)) + 1
        for a, b in zip(crossing[:-1], crossing[1:]):
            seg = x[a:b]
            if np.any(np.abs(np.diff(seg)) >= np.pi):
                continue
            peaks.append(float(np.max(np.abs(seg))))
            durations.append((b - a) * dt)
            ends.append(int(rows[b - 1]))
    return np.array(peaks), np.array(durations), np.array(ends, dtype=int)
