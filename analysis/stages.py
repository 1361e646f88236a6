"""The paper's three stages, read off a run (Sec. III, "Astro-baby").

1. *null-angle goal*: the learner's first "feature found" event on the axis's
   angle -- a feature made of the percept channel that carries it ("make f =
   c": a generalization found the angle to keep constant); when the channel is
   not known, the first "feature found" or "goal passed" event on any;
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

A stage not reached is ``None``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .bangbang import Characterisation, attitude_levels, characterise
from .traces import Trace

__all__ = ["Stages", "Window", "windows", "detect", "series_arrays"]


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
    levels = attitude_levels(events)
    out = []
    for start in range(0, int(trace.step[-1]) + 1, size):
        rows = (trace.step >= start) & (trace.step < start + size)
        if rows.any():
            out.append(Window(start, characterise(trace, levels, rows)))
    return out


def _first_event(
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
    first = _first_event(events, kinds, channel=channel)
    null_angle = None if first is None else int(first["step"])
    feature = None
    if first is not None:
        found = _first_event(events, ("feature found",), channel=channel)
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
    delta = _first_event(events, ("feature found",), "delta", channel)
    delta_step = None if delta is None else int(delta["step"])
    candidates = [(s, by) for s, by in ((chatter, "chatter"), (delta_step, "delta feature")) if s is not None]
    free, by = min(candidates) if candidates else (None, None)
    formed = _first_event(events, ("bang-bang goal passed",), channel=channel)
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
