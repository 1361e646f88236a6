"""``sweep.csv``: one row per run of a sweep, the figures each run's folder gives.

Columns, in this order: ``case``, ``baseline`` (empty for a case; ``random``, ``time-optimal`` or
``lqr`` for a baseline run), ``seed``, one column per override (its dotted path; the value as
JSON), then :data:`FIGURES`, then ``status`` (``ok``: the run ended normally -- its steps done, its episode count
reached, or a component ended the simulation, which its ``summary.json`` says; ``failed``), ``run`` (the run's folder,
relative to the sweep's) and ``error``.  A figure a run cannot give (no episode reached, no
learner, no random baseline in the sweep) is empty.

The figures of one run (:func:`run_figures`), over the last fifth of its finished episodes (at
least one), as ``astrobaby run``'s last line counts them:

* ``episodes`` -- episodes finished;
* ``reached_last_fifth`` -- the fraction reached;
* ``distance_per_step_last_fifth`` -- mean ``distance_per_step`` (start distance / steps: the
  paper's learning-curve value, higher is better);
* ``ratio_to_random`` -- that mean over the random baseline's on the same seed;
* ``steps_over_t_optimal`` -- median ``steps / t_optimal`` of the reached episodes (1 is the
  rest-to-rest time-optimal bound);
* ``steps_to_half_reach`` -- over all the episodes: the run's steps until the end of the first
  :data:`COMPETENCE_WINDOW` consecutive episodes of which at least half reached (how long learning
  takes; empty if no such window);
* ``spread_second_half`` -- the standard deviation of ``distance_per_step`` over the second half of
  the finished episodes (how steady the learning curve is: the paper's case 2 against case 1);
* ``relative_spread_second_half`` -- that standard deviation over the mean (the coefficient of
  variation: how steady, whatever the curve's height; empty when the mean is not above 0);
* ``schema_growth_last_quarter`` -- the relative growth of the episodes' logged ``n_schemata`` over
  the last quarter of the run's steps (from the last episode ending by three quarters of them to the
  last one; whether the schema count levels off, the paper's case 3); empty without that column or
  with no schema by then;
* ``n_schemata``, ``n_killed`` -- schemata alive and killed at the end (what the components'
  summaries report as ``schemata`` and ``killed``);
* ``stage3_chatter_drop``, ``stage3_overshoot_drop`` -- with stage 3's levels (``damping.form``): the
  angle error's chatter amplitude and overshoot over the 20 episodes before a level formed against
  as many after, the median over the axes where one formed (:func:`stage3_figures`; above 1: it fell);
* ``wall_time_s`` -- the run's wall time.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from astrobaby.analysis.rundir import read_episodes, read_summary

__all__ = [
    "FIGURES",
    "run_figures",
    "last_fifth",
    "steps_to_half_reach",
    "growth_last_quarter",
    "stage3_figures",
    "write_sweep_csv",
    "read_sweep_csv",
    "read_typed_csv",
    "write_table",
    "columns",
]

FIGURES = (
    "episodes",
    "reached_last_fifth",
    "distance_per_step_last_fifth",
    "ratio_to_random",
    "steps_over_t_optimal",
    "steps_to_half_reach",
    "spread_second_half",
    "relative_spread_second_half",
    "schema_growth_last_quarter",
    "n_schemata",
    "n_killed",
    "stage3_chatter_drop",
    "stage3_overshoot_drop",
    "wall_time_s",
)
#: episodes in the window of ``steps_to_half_reach``
COMPETENCE_WINDOW = 20
_HEAD = ("case", "baseline", "seed")
_TAIL = ("status", "run", "error")


def last_fifth(n: int) -> slice:
    """The last fifth of ``n`` finished episodes, at least one (``reached_last_fifth`` of a run's summary)."""
    return slice(n - max(1, n // 5), n)


def run_figures(run: Path) -> dict[str, Any]:
    """The figures of the results folder ``run`` (``ratio_to_random`` is the sweep's: None here)."""
    summary = read_summary(run)
    episodes = read_episodes(run)
    out: dict[str, Any] = dict.fromkeys(FIGURES)
    out["wall_time_s"] = summary.get("wall_time_s")
    components = [c for c in (summary.get("components") or {}).values() if isinstance(c, dict)]
    for figure, key in (("n_schemata", "schemata"), ("n_killed", "killed")):
        counts = [c[key] for c in components if isinstance(c.get(key), (int, float))]
        out[figure] = float(sum(counts)) if counts else None
    if any(e.get("kind") == "bang-bang goal passed" for c in components for e in c.get("events") or ()):
        out.update(stage3_figures(run))
    if episodes is None:
        out["episodes"] = 0
        return out
    n = len(episodes["episode"])
    tail = last_fifth(n)
    out["episodes"] = n
    if "reached" in episodes:
        out["reached_last_fifth"] = float(np.mean(episodes["reached"][tail] > 0.5))
        if "steps" in episodes:
            out["steps_to_half_reach"] = steps_to_half_reach(episodes["reached"] > 0.5, episodes["steps"])
    if "distance_per_step" in episodes:
        out["distance_per_step_last_fifth"] = float(np.mean(episodes["distance_per_step"][tail]))
        if n >= 2:
            half = episodes["distance_per_step"][n // 2 :]
            out["spread_second_half"] = float(np.std(half))
            mean = float(np.mean(half))
            out["relative_spread_second_half"] = out["spread_second_half"] / mean if mean > 0 else None
    if "n_schemata" in episodes and "start_step" in episodes and "steps" in episodes:
        out["schema_growth_last_quarter"] = growth_last_quarter(
            episodes["start_step"] + episodes["steps"], episodes["n_schemata"]
        )
    if "t_optimal" in episodes and "reached" in episodes:
        ok = (episodes["reached"][tail] > 0.5) & (episodes["t_optimal"][tail] > 0)
        if ok.any():
            out["steps_over_t_optimal"] = float(
                np.median(episodes["steps"][tail][ok] / episodes["t_optimal"][tail][ok])
            )
    return out


def stage3_figures(run: Path) -> dict[str, float | None]:
    """``stage3_chatter_drop`` and ``stage3_overshoot_drop``: the angle error's chatter amplitude and
    overshoot over the 20 episodes before stage 3's level formed, over those of as many after, the median
    over the axes where it formed (:func:`~astrobaby.analysis.analyze.stage3_settling`; None without
    them, or on a plant the analysis does not read)."""
    from astrobaby.analysis.analyze import stage3_settling  # python-control and the traces: only here
    from astrobaby.analysis.runs import RunError

    try:
        found = stage3_settling(run)
    except RunError:
        found = []
    out = {}
    for figure, drops in (
        ("stage3_chatter_drop", [s.chatter_drop for s in found]),
        ("stage3_overshoot_drop", [s.overshoot_drop for s in found]),
    ):
        known = [d for d in drops if d is not None]
        out[figure] = float(np.median(known)) if known else None
    return out


def growth_last_quarter(ends: np.ndarray, counts: np.ndarray) -> float | None:
    """The relative growth of ``counts`` (logged at the episodes' ``ends``, in steps) from the last
    episode ending by three quarters of the last end to the last episode; None with no count then."""
    ends, counts = np.asarray(ends, dtype=float), np.asarray(counts, dtype=float)
    before = np.flatnonzero(ends <= 0.75 * ends[-1])
    if not before.size or counts[before[-1]] <= 0:
        return None
    return float(counts[-1] / counts[before[-1]] - 1.0)


def steps_to_half_reach(reached: np.ndarray, steps: np.ndarray, window: int = COMPETENCE_WINDOW) -> float | None:
    """Steps (summed over the episodes) until the end of the first ``window`` consecutive episodes
    of which at least half reached; None if there is no such window."""
    if len(reached) < window:
        return None
    counts = np.convolve(np.asarray(reached, dtype=float), np.ones(window), mode="valid")
    hits = np.flatnonzero(counts >= window / 2)
    return float(np.sum(steps[: hits[0] + window])) if hits.size else None


def columns(override_paths: Sequence[str]) -> list[str]:
    """The header of ``sweep.csv`` for a sweep with these override paths."""
    return [*_HEAD, *override_paths, *FIGURES, *_TAIL]


def write_sweep_csv(path: Path, rows: Sequence[dict[str, Any]], override_paths: Sequence[str]) -> None:
    """Write ``rows`` (dicts with the keys of :func:`columns`; overrides under ``"overrides"``) atomically."""
    header = columns(override_paths)
    cells = []
    for row in rows:
        overrides = row.get("overrides") or {}
        cells.append(
            [
                (json.dumps(overrides[name]) if name in overrides else "") if name in override_paths else row.get(name)
                for name in header
            ]
        )
    write_table(path, header, cells)


def write_table(path: Path, header: Sequence[str], rows: Sequence[Sequence[Any]]) -> None:
    """A CSV file written atomically (a temporary file, then renamed): floats as ``repr``, None and
    non-finite numbers empty."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows([_cell(v) for v in row] for row in rows)
    tmp.replace(path)


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if not np.isfinite(value) else repr(value)
    return str(value)


def read_sweep_csv(path: Path) -> list[dict[str, Any]]:
    """``sweep.csv`` as dicts: figures as floats (None when empty), ``seed`` an int, the rest text."""
    return read_typed_csv(path, ints=("seed",), floats=FIGURES)


def read_typed_csv(path: Path, ints: Sequence[str], floats: Sequence[str]) -> list[dict[str, Any]]:
    """A CSV file with a header as dicts: the ``ints`` columns as ints, the ``floats`` as floats (None
    when empty), the rest text (``sweep.csv``, ``summary.csv``)."""
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    out = []
    for row in rows:
        parsed: dict[str, Any] = dict(row)
        for name in ints:
            parsed[name] = int(row[name])
        for name in floats:
            parsed[name] = float(row[name]) if row.get(name) else None
        out.append(parsed)
    return out
