"""The paper's three stages, read off a run (Sec. III, "Astro-baby").

1. *null-angle goal*: the learner's first "feature found" event on the axis's
   angle -- a feature made of the percept channel that carries it ("make f =
   c": a generalization found the angle to keep constant); when the channel is
   not known, the first "feature found" or "goal passed" event on any.  The
   findings of a plan the learner dropped later ("plan dropped",
   ``generalization.judge_after``) are not stage 1: the first after the last drop is;
2. *bang-bang*: the first window of steps, after stage 1, in which at least
   ``saturation`` (90 %) of the attitude level's non-zero commands sit at the
   channel's bound;
3. *oscillation-free*: the learner's "bang-bang goal passed" event on the axis's
   channel -- the level formed whose goal is the bang-bang level's objective
   ("make f = c and df = 0", :mod:`astrobaby.controller.damping`); and, as a
   criterion of its own (``oscillation_free``), the first window, after stage 2,
   in which the angle-error chatter amplitude falls below ``threshold`` -- or the
   first feature on the delta of the axis's channel the learner found (the
   paper's third stage uses deltas), whichever comes first.

A stage not reached is ``None``.  What stage 3's level changed (:func:`settling`): the angle error's
chatter amplitude and overshoot over the episodes before its event and as many after.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .bangbang import Characterisation, attitude_levels, characterise, stage3_levels
from .traces import Trace, half_cycles

__all__ = [
    "SETTLING_EPISODES",
    "Settling",
    "Stages",
    "Window",
    "windows",
    "detect",
    "first_event",
    "overshoots",
    "settling",
    "series_arrays",
]


@dataclass(frozen=True)
class Window:
    start: int  # first step of the window
    stats: Characterisation


@dataclass(frozen=True)
class Stages:
    null_angle: int | None
    null_angle_feature: str | None
    bang_bang: int | None
    oscillation_free: int | None
    oscillation_free_by: str | None  # "chatter" | "delta feature" | None
    delta_feature: int | None
    channel: int | None = None  # the learner's percept channel of the axis's angle (None: any)
    level_formed: int | None = None  # the step of stage 3's "bang-bang goal passed" event
    level_goal: str | None = None  # ... and the goal it passed

    @property
    def stage3(self) -> int | None:
        """Stage 3's step: its level's forming, else (no such level) the chatter criterion's."""
        return self.oscillation_free if self.level_formed is None else self.level_formed


def windows(trace: Trace, events: list[dict] | None, size: int) -> list[Window]:
    """Characterisation of consecutive windows of ``size`` steps."""
    levels, stage3 = attitude_levels(events), stage3_levels(events)
    out = []
    for start in range(0, int(trace.step[-1]) + 1, size):
        rows = (trace.step >= start) & (trace.step < start + size)
        if rows.any():
            out.append(Window(start, characterise(trace, levels, rows, stage3)))
    return out


def _of_kept_plans(events: list[dict] | None) -> list[dict]:
    """``events`` without the findings and goal passings of plans dropped later (at or before the last
    "plan dropped" event's step)."""
    drops = [int(e["step"]) for e in events or () if e["kind"] == "plan dropped"]
    if not drops:
        return list(events or ())
    last = max(drops)
    return [e for e in events if not (e["kind"] in ("feature found", "goal passed") and int(e["step"]) <= last)]


def first_event(
    events: list[dict] | None, kinds: tuple[str, ...], feature_kind: str | None = None, channel: int | None = None
):
    """The first event of ``kinds`` (of ``feature_kind``; on percept ``channel``), or None."""
    for e in events or ():
        if (
            e["kind"] in kinds
            and (feature_kind is None or e.get("feature_kind") == feature_kind)
            and (channel is None or channel in (e.get("channels") or ()))
        ):
            return e
    return None


def detect(
    events: list[dict] | None,
    series: list[Window],
    saturation: float = 0.9,
    threshold: float = 0.05,
    min_commands: int = 20,
    min_half_cycles: int = 3,
    channel: int | None = None,
) -> Stages:
    """The steps at which the stages appear on one axis (see the module docstring).

    ``channel``: the learner's percept channel that carries the axis's angle; the
    features of stages 1 and 3 are those on it (None: on any channel).
    """
    kinds = ("feature found",) if channel is not None else ("feature found", "goal passed")
    kept = _of_kept_plans(events)
    first = first_event(kept, kinds, channel=channel)
    null_angle = None if first is None else int(first["step"])
    feature = None
    if first is not None:
        found = first_event(kept, ("feature found",), channel=channel)
        feature = None if found is None else f"{found.get('feature')} = {found.get('c', float('nan')):.4g}"
    bang = None
    if null_angle is not None:
        for w in series:
            s = w.stats
            if (
                w.start >= null_angle
                and s.commands >= min_commands
                and s.saturated is not None
                and s.saturated >= saturation
            ):
                bang = w.start
                break
    chatter = None
    if bang is not None:
        for w in series:
            s = w.stats
            if (
                w.start >= bang
                and s.half_cycles >= min_half_cycles
                and s.amplitude is not None
                and s.amplitude < threshold
            ):
                chatter = w.start
                break
    delta = first_event(events, ("feature found",), "delta", channel)
    delta_step = None if delta is None else int(delta["step"])
    candidates = [(s, by) for s, by in ((chatter, "chatter"), (delta_step, "delta feature")) if s is not None]
    free, by = min(candidates) if candidates else (None, None)
    formed = first_event(events, ("bang-bang goal passed",), channel=channel)
    return Stages(
        null_angle,
        feature,
        bang,
        free,
        by,
        delta_step,
        channel,
        None if formed is None else int(formed["step"]),
        None if formed is None else formed.get("goal"),
    )


def series_arrays(series: list[Window]) -> dict[str, np.ndarray]:
    """Window starts, saturated fractions and chatter amplitudes as arrays (NaN where undefined)."""

    def arr(values):
        return np.array([np.nan if v is None else v for v in values], dtype=float)

    return {
        "start": np.array([w.start for w in series]),
        "saturated": arr(w.stats.saturated for w in series),
        "amplitude": arr(w.stats.amplitude for w in series),
    }


#: episodes on each side of stage 3's event that :func:`settling` compares
SETTLING_EPISODES = 20


@dataclass(frozen=True)
class Settling:
    """The angle error over the ``episodes`` episodes before stage 3's level formed (the episode it formed
    in left out) and as many after: the chatter amplitude (the median half-cycle peak, rad) and the
    overshoot (the median of :func:`overshoots`, rad); None where there is none."""

    step: int
    episodes: int
    chatter_before: float | None
    chatter_after: float | None
    overshoot_before: float | None
    overshoot_after: float | None

    @property
    def chatter_drop(self) -> float | None:
        return _ratio(self.chatter_before, self.chatter_after)

    @property
    def overshoot_drop(self) -> float | None:
        return _ratio(self.overshoot_before, self.overshoot_after)


def _ratio(before: float | None, after: float | None) -> float | None:
    return before / after if before is not None and after is not None and after > 0 else None


def _median(x: np.ndarray) -> float | None:
    return float(np.median(x)) if x.size else None


def overshoots(e: np.ndarray, episode: np.ndarray) -> np.ndarray:
    """Per episode that crosses its target: the peak ``|e|`` from its first zero crossing to its second (to
    the episode's end when there is none) -- how far the angle swings through the target once it first
    gets there.  A jump of π or more (a wrap) is not a crossing."""
    out = []
    for k in np.unique(episode[episode >= 0]):
        x = e[episode == k]
        x = x[np.isfinite(x)]
        crossing = np.flatnonzero((np.sign(x[1:]) != np.sign(x[:-1])) & (np.abs(np.diff(x)) < np.pi)) + 1
        if crossing.size:
            end = crossing[1] if crossing.size > 1 else len(x)
            out.append(float(np.max(np.abs(x[crossing[0] : end]))))
    return np.array(out)


def settling(trace: Trace, step: int, episodes: int = SETTLING_EPISODES) -> Settling | None:
    """:class:`Settling` around ``step`` (stage 3's event): up to ``episodes`` episodes on each side, as many
    on both; None when either side has none."""
    at = trace.episode[min(np.searchsorted(trace.step, step), len(trace.step) - 1)]
    known = np.unique(trace.episode[trace.episode >= 0])
    n = min(episodes, int(np.sum(known < at)), int(np.sum(known > at)))
    if n < 1:
        return None
    sides = []
    for rows in ((trace.episode >= at - n) & (trace.episode < at), (trace.episode > at) & (trace.episode <= at + n)):
        peaks, _, _ = half_cycles(trace.e[rows], trace.episode[rows], trace.dt)
        sides.append((_median(peaks), _median(overshoots(trace.e[rows], trace.episode[rows]))))
    (cb, ob), (ca, oa) = sides
    return Settling(int(step), n, cb, ca, ob, oa)
