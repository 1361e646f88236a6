"""What a run leaves on disk besides the signals: ``summary.json``, ``episodes.csv``, and what
the post-run writers of other packages add (figures)."""

from __future__ import annotations

import csv
import json
import platform
import sys
from importlib.metadata import PackageNotFoundError, entry_points, version
from pathlib import Path
from typing import Any

from .execution import Execution, Observer
from .manipulators import Episodes

__all__ = ["package_versions", "write_summary", "write_results", "EpisodeLog"]

_PACKAGES = ("astrobaby", "exudyn", "fmpy", "numpy", "scipy", "control", "pydantic", "pyyaml")


def package_versions() -> dict[str, str]:
    """Versions of Python and of the packages a run depends on."""
    out = {"python": platform.python_version()}
    for name in _PACKAGES:
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = "not installed"
    return out


def write_summary(path: Path, summary: dict[str, Any]) -> None:
    """Write ``summary.json`` atomically (a crash never leaves half a file)."""
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(summary, indent=2, default=str) + "\n", encoding="utf-8")
    tmp.replace(path)


def write_results(out: Path, summary: dict[str, Any]) -> dict[str, list[str]]:
    """Call every post-run writer of the ``astrobaby.results`` entry-point group.

    A writer is ``writer(out, summary) -> list of paths written`` (``analysis``
    registers its figures this way; ``cosim`` imports no such package).  A writer
    that fails prints one warning line and the others still run: what the run
    wrote stays.  Returns, per writer, the files it wrote, relative to ``out``.
    """
    written: dict[str, list[str]] = {}
    for ep in sorted(entry_points(group="astrobaby.results"), key=lambda e: e.name):
        try:
            files = ep.load()(out, summary)
        except Exception as exc:  # a broken writer must not cost the run's results
            what = " ".join(f"{type(exc).__name__}: {exc}".split())
            print(
                f"astrobaby: warning: results writer {ep.name} ({ep.value}) failed, its files are missing: {what}",
                file=sys.stderr,
            )
            continue
        written[ep.name] = [
            (Path(f).relative_to(out) if Path(f).is_relative_to(out) else Path(f)).as_posix() for f in files
        ]
    return written


class EpisodeLog(Observer):
    """Appends each finished episode of an :class:`Episodes` manipulator to ``episodes.csv``.

    Columns: ``episode, start_step, steps, reached, start_distance, end_distance,
    distance_per_step`` -- ``start_distance`` is the reach signal at the start
    (the distance to the beacon in the paper's protocol) and
    ``distance_per_step`` the paper's learning-curve value, start distance / steps
    -- then the scenario's ``episodes.log`` columns (e.g. ``t_optimal``, ``n_schemata``).
    ``append``: add the rows to the file's (a run continued in its own folder; the header is
    there already).
    """

    COLUMNS = ("episode", "start_step", "steps", "reached", "start_distance", "end_distance", "distance_per_step")

    def __init__(self, path: Path, episodes: Episodes, append: bool = False):
        self.path = Path(path)
        self.episodes = episodes
        self.append = append
        self._written = 0
        self._file = None

    def header(self) -> list[str]:
        """The first row of the file."""
        return [*self.COLUMNS, *self.episodes.log]

    def simulation_initialized(self, execution: Execution) -> None:
        self._file = open(self.path, "a" if self.append else "w", newline="", encoding="utf-8")
        self._writer = csv.writer(self._file)
        self._extra = list(self.episodes.log)
        if not self.append:
            self._writer.writerow(self.header())

    def step_complete(self, execution: Execution) -> None:
        finished = self.episodes.finished
        if len(finished) == self._written:
            return
        for e in finished[self._written :]:
            dps = e.start_value / e.steps if e.steps else float("nan")
            self._writer.writerow(
                [
                    e.episode,
                    e.start_step,
                    e.steps,
                    int(e.reached),
                    repr(e.start_value),
                    repr(e.end_value),
                    repr(dps),
                    *(repr(e.log.get(c, float("nan"))) for c in self._extra),
                ]
            )
        self._written = len(finished)
        self._file.flush()

    def simulation_ended(self, execution: Execution, error: BaseException | None) -> None:
        if self._file is not None:
            self.step_complete(execution)
            self._file.close()
            self._file = None
