"""Observers: they only read the execution.

* :class:`Recorder` streams recorded variables to ``signals.csv`` (first
  column ``time``, then each element under its exact name, e.g.
  ``robot.position[0]``), flushing as it goes so that an error loses nothing.
* :class:`Progress` draws a progress bar (tqdm) on stderr.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from tqdm import tqdm

from .execution import Execution, Observer
from .variables import VarRef, element_names

__all__ = ["Recorder", "Progress", "record_columns"]


def record_columns(execution_or_system, refs: Sequence[VarRef]) -> list[str]:
    """Column names for ``refs``: vectors expand to one column per element."""
    system = getattr(execution_or_system, "system", execution_or_system)
    cols = []
    for r in refs:
        var, r = system.resolve(r)
        if r.index is not None:
            cols.append(str(r))
        else:
            cols.extend(f"{r.component}.{n}" for n in element_names(var.name, var.shape))
    return cols


class Recorder(Observer):
    """Writes ``time`` and the values of ``refs`` after setup and after every ``interval``-th step.

    ``bare_names``: columns without the component prefix (``x`` rather than
    ``fmu.x``), as fmi-cross-check results of a single FMU.  ``continued``: the run
    continues an earlier one, whose last row is the state it continues from: no row
    after setup; ``append``: and its rows go on in that run's file (the header is there).
    """

    def __init__(
        self,
        path: str | Path,
        refs: Sequence[VarRef],
        interval: int = 1,
        flush_every: int = 200,
        bare_names: bool = False,
        continued: bool = False,
        append: bool = False,
    ):
        self.path = Path(path)
        self.refs = list(refs)
        self.bare_names = bare_names
        self.interval = int(interval)
        self.flush_every = int(flush_every)
        self.continued, self.append = continued, append
        self.rows = 0
        self._file = None
        self._writer = None

    def header(self, system) -> list[str]:
        """The first row of the file, for the components of ``system``."""
        cols = record_columns(system, self.refs)
        if self.bare_names:  # one component: its variable names as the FMU has them
            cols = [c.split(".", 1)[1] for c in cols]
        return ["time", *cols]

    def simulation_initialized(self, execution: Execution) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "a" if self.append else "w", newline="", encoding="utf-8")
        self._writer = csv.writer(self._file)
        if not self.append:
            self._writer.writerow(self.header(execution))
        if not self.continued:
            self._write(execution)

    def flush(self) -> None:
        """Put the rows so far into the file."""
        if self._file is not None:
            self._file.flush()

    def step_complete(self, execution: Execution) -> None:
        if execution.n % self.interval == 0:
            self._write(execution)

    def _write(self, execution: Execution) -> None:
        row = [repr(execution.time)]
        for r in self.refs:
            v = execution.value(r)
            if isinstance(v, np.ndarray):  # as plain floats: the same text as repr(float(x)) of each, faster
                row.extend(map(repr, np.asarray(v, dtype=float).ravel().tolist()))
            else:
                row.append(v if isinstance(v, str) else repr(float(v)))
        self._writer.writerow(row)
        self.rows += 1
        if self.rows % self.flush_every == 0:
            self._file.flush()

    def simulation_ended(self, execution: Execution, error: BaseException | None) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None


class Progress(Observer):
    """A tqdm progress bar over ``total`` steps (disabled when ``enabled`` is False)."""

    def __init__(self, total: int, description: str = "", enabled: bool = True):
        self.total = total
        self.description = description
        self.enabled = enabled
        self._bar = None

    def simulation_initialized(self, execution: Execution) -> None:
        self._bar = tqdm(
            total=self.total,
            desc=self.description,
            unit="step",
            disable=not self.enabled,
            dynamic_ncols=True,
            mininterval=0.2,
        )

    def step_complete(self, execution: Execution) -> None:
        self._bar.update(1)

    def simulation_ended(self, execution: Execution, error: BaseException | None) -> None:
        if self._bar is not None:
            if error is None and execution.interrupted is None and self._bar.n < self.total:  # an episode count
                self._bar.total = self._bar.n
                self._bar.set_postfix_str("done: episode count reached", refresh=False)
                self._bar.refresh()
            self._bar.close()
