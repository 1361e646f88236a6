"""Run a scenario into a results folder: ``signals.csv``, ``episodes.csv``, ``summary.json``,
then the post-run writers (figures) of the ``astrobaby.results`` entry points."""

from __future__ import annotations

import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from .continuation import Continuation, last_episode, read_record, trim_csv
from .execution import Execution, Observer
from .manipulators import EpisodeRecord
from .observers import Progress, Recorder
from .results import EpisodeLog, package_versions, write_results, write_summary
from .scenario import MAX_STEPS, Built, Scenario

__all__ = [
    "run_scenario",
    "continued_record",
    "continue_files",
    "reached_last_fifth",
    "stop_on_signals",
    "STOP_SIGNALS",
]

#: the signals that stop a run between two steps
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def run_scenario(
    scenario: Scenario,
    out: Path,
    seed: int | None = None,
    steps: int | None = None,
    progress: bool = True,
    resume: Path | None = None,
    observers: Sequence[Observer] = (),
) -> dict[str, Any]:
    """Build, run and record ``scenario`` into ``out``; returns the summary.

    ``resume``: a previous run's folder that the components continue from: each
    component type that keeps files (``run_dir=True``) takes its own from there
    into ``out`` (see :mod:`astrobaby.cosim.slave`); ``out`` may be that folder.
    ``observers``: more observers of the execution (a sweep's progress report).
    The summary is written whatever happens; on an error it says so
    (``status: error``) and the error propagates.  A component that asks to end the
    simulation (an FMU's FMI termination) ends the run normally: ``status: terminated``
    and ``terminated: {component, time}``.  ``summary.json`` is written first with
    ``status: running``.  SIGINT and SIGTERM (in the main thread, :func:`stop_on_signals`)
    stop the run before its next step; it then ends as any other -- the components
    terminated (the learner commits its knowledge base), ``status: interrupted`` with
    ``interrupted: {signal, step, time}`` -- but no figures are drawn.
    """
    spec = scenario.spec
    seed = spec.seed if seed is None else seed
    out = Path(out).resolve()  # every file of the run, whatever the components do with the working directory
    built = scenario.build(seed=seed, steps=steps, run_dir=out, resume=None if resume is None else Path(resume))
    out.mkdir(parents=True, exist_ok=True)
    record = None if resume is None else continued_record(built, Path(resume))
    recorder = Recorder(out / "signals.csv", built.record, spec.record_interval, continued=record is not None)
    log = None if built.episodes is None else EpisodeLog(out / "episodes.csv", built.episodes)
    first = 0 if record is None else record["step"]
    carry = record is not None and continue_files(record, Path(resume), out, spec, built, recorder, log)
    continuation = Continuation(built.keepers, built.episodes, record, carry, spec.checkpoint_every)
    observers = [recorder, Progress(built.steps, spec.name, enabled=progress), *observers]
    manipulators = [continuation]
    if built.episodes is not None:
        manipulators.append(built.episodes)
        observers.append(log)
        # at an episode's end: the signals so far on disk, the record kept (with the knowledge), its row written
        built.episodes.boundaries += [lambda _: recorder.flush(), continuation.keep, log.step_complete]
    execution = Execution(built.algorithm, spec.step, spec.start_time, observers, manipulators, first)
    summary: dict[str, Any] = {
        "scenario": spec.name,
        "scenario_file": str(Path(scenario.path).resolve()) if scenario.path else None,
        "seed": seed,
        "step_size": spec.step,
        "algorithm": spec.algorithm,
        "order": built.algorithm.order,
        "channel_permutation": built.permutations or None,
        "resumed_from": str(resume) if resume is not None else None,
        "first_step": None if record is None else first,
        "status": "running",
    }
    # a resume refused before its first step leaves the folder it was to continue in as it was
    in_place = resume is not None and Path(resume).resolve() == out and (out / "summary.json").is_file()
    earlier = (out / "summary.json").read_bytes() if in_place else None
    write_summary(out / "summary.json", summary)  # a run that dies without a word still leaves one
    t0 = time.perf_counter()
    draw = True
    try:
        with stop_on_signals(execution.stop):
            execution.run(built.steps)
        summary["status"] = "ok" if execution.terminated is None else "terminated"
        if execution.terminated is not None:  # a component asked to end the simulation: a normal end
            component, at = execution.terminated
            summary["terminated"] = {"component": component, "time": at}
        if execution.interrupted is not None:
            summary["status"] = "interrupted"
            summary["interrupted"] = {"signal": execution.interrupted, "step": execution.n, "time": execution.time}
            draw = False
    except BaseException as exc:
        summary["status"] = "error"
        summary["error"] = f"{type(exc).__name__}: {exc}"
        draw = isinstance(exc, Exception) and execution.n > first  # a run that never stepped has nothing to draw
        raise
    finally:
        summary.update(
            {
                "steps": execution.n,
                "end_time": execution.time,
                "wall_time_s": time.perf_counter() - t0,
                "episodes": len(built.episodes.finished) if built.episodes else None,
                "reached_last_fifth": reached_last_fifth(built.episodes.finished) if built.episodes else None,
                "files": sorted(p.name for p in out.iterdir() if p.is_file()) + ["summary.json"],
                "versions": package_versions(),
                "components": {n: s.summary() for n, s in built.system.slaves.items() if hasattr(s, "summary")},
            }
        )
        summary["files"] = sorted(set(summary["files"]))
        if earlier is not None and summary["status"] == "error" and execution.n == first:
            (out / "summary.json").write_bytes(earlier)
        else:
            write_summary(out / "summary.json", summary)
        if draw:  # figures etc. of what was written, also after an error; not after a signal
            summary["results"] = write_results(out, summary)
            write_summary(out / "summary.json", summary)
    return summary


def continued_record(built: Built, resume: Path) -> dict | None:
    """The record of the run in ``resume`` that the first keeper of ``built`` gives back, checked
    (:func:`read_record`); None when none holds one (files kept before records were)."""
    for name in built.keepers:
        record = built.system.slaves[name].kept_run_state()
        if record is not None:
            return read_record(record, resume, built.steps, MAX_STEPS)
    return None


def continue_files(
    record: dict, resume: Path, out: Path, spec, built: Built, recorder: Recorder, log: EpisodeLog | None
) -> bool:
    """Ready the files of a run that continues ``record``, the run in ``resume``: into that folder
    itself (``out``), ``recorder`` and ``log`` append to its files, cut first to their rows up to the
    cut (of a time up to the record's, of an episode before its next).  Returns whether the record's
    last finished episode is to be this run's first row (the run in ``resume`` did not write it)."""
    in_place = resume.resolve() == out
    signals, rows = out / "signals.csv", out / "episodes.csv"
    cut = spec.start_time + record["step"] * spec.step  # the time of the last row to keep
    recorder.append = in_place and signals.is_file()
    if recorder.append:
        trim_csv(signals, recorder.header(built.system), lambda row: float(row[0]) <= cut)
    episodes = record["episodes"]
    if log is None or episodes is None:
        return False
    log.append = in_place and rows.is_file()
    if log.append:
        trim_csv(rows, log.header(), lambda row: int(row[0]) < episodes["episode"])
    written = last_episode(resume / "episodes.csv")
    last = episodes["last"]
    return last is not None and (written is None or written < last["episode"])


@contextmanager
def stop_on_signals(stop: Callable[[str], None]) -> Iterator[None]:
    """While inside, SIGINT and SIGTERM call ``stop(name)`` (``"SIGINT"``, ``"SIGTERM"``) instead of
    ending the process; a second signal raises :class:`KeyboardInterrupt` where the program is.

    The handlers that were there are restored on leaving.  Outside the main thread (a sweep's
    Dask worker runs a scenario in a worker thread) no handler can be installed: nothing is done.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    asked: list[str] = []

    def handler(signum: int, frame: object) -> None:
        if asked:  # asked once already and still running (a long step): stop now
            raise KeyboardInterrupt
        asked.append(signal.Signals(signum).name)
        stop(asked[0])

    previous = {s: signal.signal(s, handler) for s in STOP_SIGNALS}
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, signal.SIG_DFL if h is None else h)


def reached_last_fifth(finished: Sequence[EpisodeRecord]) -> float | None:
    """The fraction of the last fifth of the finished episodes (at least one) that were reached; None if none."""
    if not finished:
        return None
    tail = finished[-max(1, len(finished) // 5) :]
    return sum(e.reached for e in tail) / len(tail)
