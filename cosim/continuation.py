"""Continuing a run: the record a run keeps at episode boundaries (every ``checkpoint_every`` steps)
and at its end, and how a run resumed from it takes it up.

The record is the master's, JSON-able::

    {"format": 1, "step": 5600,                     # the step count at the cut
     "episodes": {"episode": 14, "rng": {...}, "last": {...}},   # Episodes.run_state, or None
     "components": {"robot": {"noise": {...}}}}    # Slave.run_state of those that have one

The master gives it to every component that keeps files (``run_dir``), which keeps it with them
in one commit (the learner: in its knowledge base's ``meta``, in the transaction that saves its
knowledge), so that what the files hold and what the record says never disagree, whatever kills
the process.  A run resumed from those files (``--resume DIR``) gets the record back from the
component, sets its clock to the record's step, gives each component its state after setup and
the episodes theirs; the random streams go on where they were, and a run cut at an episode's end
and resumed gives the rows one uninterrupted run gives.  Into its own folder it appends to
``signals.csv`` and ``episodes.csv``, after removing the rows written after the cut (a run killed
or failed after its last record).
"""

from __future__ import annotations

import csv
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from .algorithm import blame
from .errors import ScenarioError
from .execution import Execution, Manipulator
from .manipulators import Episodes

__all__ = ["FORMAT", "Continuation", "read_record", "trim_csv", "last_episode"]

#: the record's format
FORMAT = 1


class Continuation(Manipulator):
    """Keeps the record at episode boundaries (:meth:`keep`, one of the episodes' ``boundaries``)
    and when the run ends without an error; takes up ``record`` (that of the run resumed, or None)
    when it starts.  First among the manipulators, so that the episodes begin from its state.

    Parameters
    ----------
    keepers : sequence of str
        The components that keep files (``run_dir``): they keep the record.
    episodes : Episodes, optional
    record : mapping, optional
        The record of the run continued (:func:`read_record`).
    carry : bool
        The record's last finished episode is not in the continued run's ``episodes.csv``: it is
        this run's first row.
    every : int
        Steps between two records kept during the run (the scenario's ``checkpoint_every``): at the
        first episode's end, then at the first episode's end at least this many steps after the last
        record (0: at every episode's end).  A kill loses the steps since the last record; a resumed
        run gives the same rows whichever episode's end it continues from.
    """

    def __init__(
        self,
        keepers: Sequence[str],
        episodes: Episodes | None,
        record: Mapping | None = None,
        carry: bool = False,
        every: int = 0,
    ):
        self.keepers, self.episodes, self.record, self.carry = list(keepers), episodes, record, carry
        self.every = every
        self._kept: int | None = None  # the step of the last record kept by this run

    def simulation_initialized(self, execution: Execution) -> None:
        if self.record is None:
            return
        slaves = execution.system.slaves
        for name, state in self.record["components"].items():
            if name in slaves:
                with blame(name, "continue_run"):
                    slaves[name].continue_run(state)
        if self.episodes is not None and self.record["episodes"] is not None:
            try:
                self.episodes.continue_run(self.record["episodes"], self.carry)
            except (AttributeError, KeyError, TypeError, ValueError) as exc:
                raise ScenarioError(f"the episodes' state of the run continued is not readable ({exc})") from None

    def keep(self, execution: Execution) -> None:
        """Give the record of this moment (an episode's end, between two steps) to every keeper, when
        ``every`` steps have passed since the last (at the first episode's end of the run, always)."""
        if self._kept is not None and execution.n - self._kept < self.every:
            return
        self._kept = execution.n
        self._keep(execution, ending=False)

    def simulation_ending(self, execution: Execution, error: BaseException | None) -> None:
        if error is None:  # after an error the last boundary's record stands: what failed is not trusted
            self._keep(execution, ending=True)

    def _keep(self, execution: Execution, ending: bool) -> None:
        slaves = execution.system.slaves
        components = {}
        for name, slave in slaves.items():
            with blame(name, "run_state"):
                state = slave.run_state()
            if state is not None:
                components[name] = state
        record = {
            "format": FORMAT,
            "step": execution.n,
            "episodes": None if self.episodes is None else self.episodes.run_state(execution, ending),
            "components": components,
        }
        for name in self.keepers:
            with blame(name, "keep_run_state"):
                slaves[name].keep_run_state(record)


def read_record(record: Any, source: Path, steps: int, most: int) -> dict:
    """``record`` (what a component gave back) checked: a one-line :class:`ScenarioError`
    naming ``source`` (the ``--resume`` folder) when it is not one, or when its step and the
    ``steps`` to run would pass ``most``."""

    def bad(what: str) -> ScenarioError:
        return ScenarioError(f"--resume {source}: the run state its files keep is not readable ({what})")

    if not isinstance(record, dict) or record.get("format") != FORMAT:
        raise bad(f"not a run state of format {FORMAT}")
    step = record.get("step")
    if type(step) is not int or not 0 <= step <= most:
        raise bad(f"step {step!r}")
    if not isinstance(record.get("components"), dict):
        raise bad("no components")
    episodes = record.get("episodes")
    if episodes is not None:
        if not _numbered(episodes) or not (episodes.get("last") is None or _numbered(episodes["last"])):
            raise bad("episodes")
    if step + steps > most:
        raise ScenarioError(f"--resume {source}: step {step} and {steps} more pass {most}, the most a run takes")
    return record


def _numbered(episode: Any) -> bool:
    """A mapping with an integer ``episode``."""
    return isinstance(episode, dict) and type(episode.get("episode")) is int


def trim_csv(path: Path, header: list[str], keep: Callable[[list[str]], bool]) -> list[str] | None:
    """Cut the CSV ``path`` after its last whole row that ``keep`` accepts (rows come in order) and
    return that row (None when none is kept).  A file whose header is not ``header`` is not
    touched: :class:`ScenarioError`, as the rows of another run cannot be continued."""
    with open(path, "r+b") as f:
        if next(csv.reader([f.readline().decode("utf-8", "replace")]), None) != header:
            raise ScenarioError(f"{path}: its columns are not this run's; it cannot be continued (give another -o)")
        end, last = f.tell(), None
        for line in iter(f.readline, b""):
            row = next(csv.reader([line.decode("utf-8", "replace")]), [])
            try:
                kept = line.endswith(b"\n") and keep(row)
            except (ValueError, IndexError):  # not a row of ours: cut here
                kept = False
            if not kept:
                break
            end, last = f.tell(), row
        f.truncate(end)
    return last


def last_episode(path: Path) -> int | None:
    """The number of the last episode in the ``episodes.csv`` at ``path`` (None: no file, no row)."""
    if not path.is_file():
        return None
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    for row in reversed(rows[1:]):
        if row and row[0].isdigit():
            return int(row[0])
    return None
