"""A results folder as the analysis reads it: files only, never running objects.

A run (``astrobaby run``) leaves ``summary.json`` (which names the scenario
file), ``signals.csv``, and -- depending on the scenario -- ``episodes.csv`` and
``kb.sqlite``.  :func:`load_run` reads them into a :class:`Run`; what a
scenario did not produce is ``None``, so that the analysis can say what it
could not do instead of failing.  A folder without a readable
``summary.json`` is not a run: :class:`RunError`.
"""

from __future__ import annotations

import csv
import json
import sqlite3
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from astrobaby.controller.knowledge import connect_read_only
from astrobaby.cosim.scenario import Scenario, load_scenario

from .rundir import RunDirError as RunError  # one error for an unreadable results folder

__all__ = ["RunError", "Run", "load_run", "read_csv", "read_events", "episode_index"]


@dataclass
class Run:
    """What one run wrote.

    Attributes
    ----------
    path : Path
    summary : dict
        ``summary.json``.
    scenario : Scenario
        The scenario the run was made from (``summary["scenario_file"]``).
    signals : dict of str to ndarray, or None
        ``signals.csv`` column by column (``"time"``, ``"robot.angles[0]"``, ...).
    episodes : dict of str to ndarray, or None
        ``episodes.csv`` column by column.
    events : list of dict, or None
        The learner's events (``kb.sqlite``, else ``summary.json``), oldest first.
    """

    path: Path
    summary: dict
    scenario: Scenario
    signals: dict[str, np.ndarray] | None
    episodes: dict[str, np.ndarray] | None
    events: list[dict] | None

    @property
    def step(self) -> float:
        """The control (communication) step, s."""
        return float(self.scenario.spec.step)

    @property
    def record_interval(self) -> int:
        return int(self.scenario.spec.record_interval)

    def components_of(self, type_name: str) -> list[str]:
        """Names of the scenario's components of ``type_name``, in declaration order."""
        return [n for n, c in self.scenario.spec.components.items() if c.type == type_name]


def read_csv(path: Path) -> dict[str, np.ndarray]:
    """A numeric CSV file with a header row, column by column (float arrays)."""
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))
    except OSError as exc:
        raise RunError(f"{path}: cannot be read ({exc.strerror})") from None
    if not rows:
        raise RunError(f"{path}: empty (no header row)")
    header, body = rows[0], [r for r in rows[1:] if r]
    try:
        data = np.array(body, dtype=float).reshape(len(body), len(header))
    except ValueError:
        raise RunError(f"{path}: not a numeric table with {len(header)} columns") from None
    return {name: data[:, k] for k, name in enumerate(header)}


def read_events(kb: Path) -> list[dict]:
    """The events of a knowledge base (``controller/knowledge.py`` schema), oldest first."""
    try:
        db = connect_read_only(kb)
        try:
            rows = db.execute("SELECT step, kind, level, schema, detail FROM events ORDER BY id").fetchall()
        finally:
            db.close()
    except sqlite3.DatabaseError as exc:
        raise RunError(f"{kb}: not a readable knowledge base ({exc})") from None
    return [{"step": s, "kind": k, "level": lv, "schema": sc, **json.loads(d)} for s, k, lv, sc, d in rows]


def _scenario_path(run_dir: Path, named: str | None) -> Path:
    if not named:
        raise RunError(f"{run_dir}/summary.json: names no scenario file (an SSP run?); analyze needs the scenario")
    p = Path(named)
    for candidate in (p, run_dir / p, run_dir / p.name):
        if candidate.is_file():
            return candidate
    raise RunError(
        f"{run_dir}/summary.json: scenario file {named} not found (run analyze from the folder the run was made in)"
    )


def load_run(path: str | Path) -> Run:
    """Read the results folder ``path`` (see the module docstring)."""
    run_dir = Path(path)
    if not run_dir.is_dir():
        raise RunError(f"{run_dir}: no such folder")
    summary_file = run_dir / "summary.json"
    if not summary_file.is_file():
        if (run_dir / "sweep.json").is_file():
            raise RunError(f"{run_dir}: a sweep's folder; analyze one of its runs ({run_dir}/runs/<case>/<seed>)")
        raise RunError(f"{run_dir}: not a run (no summary.json)")
    try:
        summary: dict[str, Any] = json.loads(summary_file.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise RunError(f"{summary_file}: not a readable summary ({exc})") from None
    if not isinstance(summary, dict):
        raise RunError(f"{summary_file}: not a run summary (not a JSON object)")
    scenario = load_scenario(_scenario_path(run_dir, summary.get("scenario_file")))
    signals = read_csv(run_dir / "signals.csv") if (run_dir / "signals.csv").is_file() else None
    episodes = read_csv(run_dir / "episodes.csv") if (run_dir / "episodes.csv").is_file() else None
    if (run_dir / "kb.sqlite").is_file():
        events = read_events(run_dir / "kb.sqlite")
    else:
        learners = [c for c in summary.get("components", {}).values() if isinstance(c, dict) and "events" in c]
        events = learners[0]["events"] if learners else None
    return Run(run_dir, summary, scenario, signals, episodes, events)


def episode_index(run: Run) -> np.ndarray | None:
    """For each row of ``signals.csv``, the episode it belongs to (-1: none), or None.

    Row ``i`` is the state after step ``i * record_interval``, written before
    the episode manipulator looks at it; so an episode starting at step ``s``
    and lasting ``n`` steps owns the rows of steps ``s + 1 .. s + n`` (its reset
    state is not recorded; the row of step ``s`` ends the episode before).
    """
    if run.signals is None or run.episodes is None or "start_step" not in run.episodes:
        return None
    steps = np.arange(len(run.signals["time"])) * run.record_interval
    out = np.full(len(steps), -1, dtype=int)
    for k, (s, n) in enumerate(zip(run.episodes["start_step"].astype(int), run.episodes["steps"].astype(int))):
        out[(steps > s) & (steps <= s + n)] = k
    return out
