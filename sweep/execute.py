"""Running a sweep on Dask: each run one task in a worker process, results into ``DIR``.

The cluster is a :class:`distributed.LocalCluster` of worker processes, one thread each (Exudyn
holds the GIL), as many as the machine has cores unless told; or, with ``scheduler``, the cluster
whose scheduler is at that address (``dask scheduler`` / ``dask worker`` started by the user).
Every worker writes its runs straight into ``DIR/runs/<case>/<seed>/``: with a cluster of other
machines, ``DIR`` must be a path that is the same, and writable, on every worker (a shared file
system), and the workers need astrobaby installed as the client has it.

A sweep is resumable: a run whose folder has a ``summary.json`` with ``status: ok`` and the same
``scenario.yaml`` is not run again (its figures are read from its folder); any other folder of a
run (killed half-way, failed, or of an earlier version of the sweep file) is made afresh.

``DIR/sweep.json`` says what ran (written at the start, completed at the end), ``DIR/sweep.csv``
holds a row per run (rewritten as each run ends), ``DIR/summary.csv`` and ``DIR/figures/`` are
written at the end.
"""

from __future__ import annotations

import datetime
import json
import logging
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from astrobaby.cosim.errors import AstrobabyError

from .spec import Job, Sweep
from .tables import FIGURES, read_sweep_csv, write_sweep_csv
from .task import TOPIC, error_line, run_task

__all__ = ["SweepError", "SweepResult", "run_sweep"]

REFRESH = 0.5  # s between progress bar updates
CONNECT_TIMEOUT = "5s"  # to reach the scheduler at --scheduler
WORKER_TIMEOUT = 120  # s for a first worker to join it


class SweepError(AstrobabyError, RuntimeError):
    """A sweep that cannot run at all (no cluster at the address, a results folder that cannot be written)."""


@dataclass
class SweepResult:
    """What :func:`run_sweep` did: the rows of ``sweep.csv``, how many runs it ran and skipped."""

    rows: list[dict[str, Any]]
    ran: int
    skipped: int
    wall_time_s: float
    failed: list[dict[str, Any]] = field(default_factory=list)


def run_sweep(
    sweep: Sweep,
    out: Path,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
) -> SweepResult:
    """Run every run of ``sweep`` not finished in ``out`` yet; write the tables and figures."""
    t0 = time.perf_counter()
    out = Path(out).resolve()
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise SweepError(f"{out}: cannot make the results folder ({exc.strerror or exc})") from None
    jobs = sweep.jobs()
    texts = {j: sweep.case(j.case).run_text(j.seed, sweep.steps) for j in jobs}
    steps = {j: sweep.case(j.case).steps(sweep.steps) for j in jobs}
    rows: dict[Job, dict[str, Any]] = {}
    todo = []
    for j in jobs:
        done = _finished(out / j.folder, texts[j])
        if done is not None:
            rows[j] = _row(sweep, j, done)
        else:
            todo.append(j)
    n_workers = max(1, min(workers or os.cpu_count() or 1, len(todo) or 1))
    where = (scheduler or f"LocalCluster({n_workers} workers)") if todo else "none (every run had finished)"
    meta = _meta(sweep, out, where, None if scheduler else n_workers if todo else 0)  # None: the cluster's own
    _write_json(out / "sweep.json", meta)
    bar = _bar(sweep, sum(steps.values()), sum(steps[j] for j in rows), len(rows), len(jobs), progress)
    try:
        if todo:
            _run(sweep, out, todo, texts, steps, rows, jobs, n_workers, scheduler, bar)
    finally:
        bar.close()
        ordered = _with_ratios(sweep, [rows[j] for j in jobs if j in rows])
        write_sweep_csv(out / "sweep.csv", ordered, sweep.override_paths)
    from .figures import write_sweep_figures
    from .statistics import write_summary_csv

    write_summary_csv(out / "summary.csv", read_sweep_csv(out / "sweep.csv"))
    write_sweep_figures(out)
    meta["finished"] = _now()
    _write_json(out / "sweep.json", meta)
    failed = [r for r in ordered if r["status"] != "ok"]  # each was said (failure_line) as it ended
    return SweepResult(ordered, len(todo), len(jobs) - len(todo), time.perf_counter() - t0, failed)


def _run(sweep, out, todo, texts, steps, rows, jobs, n_workers, scheduler, bar) -> None:
    """Submit ``todo`` to the cluster; fill ``rows`` as runs end, rewriting ``sweep.csv`` each time."""
    from distributed import Client, LocalCluster, wait
    from distributed import TimeoutError as DaskTimeout

    in_flight: dict[str, int] = {}

    def report(event) -> None:
        _, (key, n) = event
        in_flight[key] = n

    cluster = None
    try:
        if scheduler is None:
            cluster = LocalCluster(
                n_workers=n_workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",  # its HTTP server on a free port (no clash with a dashboard at 8787)
                silence_logs=logging.ERROR,
            )
            client = Client(cluster)
        else:
            try:
                client = Client(scheduler, timeout=CONNECT_TIMEOUT)
            except (OSError, DaskTimeout, ValueError) as exc:
                raise SweepError(f"--scheduler {scheduler}: no Dask scheduler answers there ({exc})") from None
        with client:
            try:
                client.wait_for_workers(1, timeout=WORKER_TIMEOUT)
            except (DaskTimeout, TimeoutError):
                raise SweepError(f"--scheduler {scheduler}: no worker joined in {WORKER_TIMEOUT} s") from None
            client.subscribe_topic(TOPIC, report)
            futures = {}
            for j in todo:
                folder = str(out / j.folder)
                future = client.submit(
                    run_task, folder, texts[j], j.seed, sweep.steps, key=f"run-{j.folder}-{time.time_ns()}", pure=False
                )
                futures[future] = j
            pending = set(futures)
            done_steps = sum(steps[j] for j in rows)
            while pending:
                try:
                    finished, pending = wait(pending, timeout=REFRESH, return_when="FIRST_COMPLETED")
                except DaskTimeout:
                    finished = set()
                for f in finished:
                    j = futures[f]
                    rows[j] = _row(sweep, j, _result(f))
                    in_flight.pop(str(out / j.folder), None)
                    done_steps += steps[j]
                    write_sweep_csv(
                        out / "sweep.csv",
                        _with_ratios(sweep, [rows[k] for k in jobs if k in rows]),
                        sweep.override_paths,
                    )
                    if rows[j]["status"] != "ok":
                        bar.write(failure_line(rows[j]), file=sys.stderr)
                bar.n = done_steps + sum(in_flight.values())
                bar.set_postfix_str(f"runs {len(rows)}/{len(jobs)}", refresh=False)
                bar.refresh()
    finally:
        if cluster is not None:
            cluster.close()


def _result(future) -> dict[str, Any]:
    """A task's result; a task that did not return (its worker died, ...) is a failed run."""
    try:
        return future.result()
    except Exception as exc:  # KilledWorker, a lost worker, an error before the run started
        return {"status": "failed", "error": error_line(exc), "figures": None}


def failure_line(row: dict[str, Any]) -> str:
    """``astrobaby: run runs/c/3 failed (case c, seed 3, fuzzy=0.5): <error>``."""
    what = [f"case {row['case']}", f"seed {row['seed']}"] + [
        f"{k}={json.dumps(v)}" for k, v in row["overrides"].items()
    ]
    return f"astrobaby: run {row['run']} failed ({', '.join(what)}): {row['error']}"


def _finished(folder: Path, text: str) -> dict[str, Any] | None:
    """The result of a run finished earlier in ``folder`` from the same ``text``, else None."""
    try:
        if (folder / "scenario.yaml").read_text(encoding="utf-8") != text:
            return None
        summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None
    if not isinstance(summary, dict) or summary.get("status") not in ("ok", "terminated"):  # terminated: ended normally
        return None
    from .tables import run_figures

    try:
        return {"status": "ok", "error": None, "figures": run_figures(folder)}
    except AstrobabyError:
        return None


def _row(sweep: Sweep, job: Job, result: dict[str, Any]) -> dict[str, Any]:
    case = sweep.case(job.case)
    row: dict[str, Any] = {
        "case": case.name,
        "baseline": case.baseline or "",
        "seed": job.seed,
        "overrides": case.overrides,
        "status": result["status"],
        "run": job.folder,
        "error": result.get("error") or "",
    }
    row.update(dict.fromkeys(FIGURES))
    row.update(result.get("figures") or {})
    return row


def _with_ratios(sweep: Sweep, rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """``ratio_to_random`` of each case's row: its distance per step over its random baseline's, same seed."""
    random = {(r["case"], r["seed"]): r.get("distance_per_step_last_fifth") for r in rows if r["status"] == "ok"}
    out = []
    for r in rows:
        r = dict(r)
        base = sweep.case(r["case"]).random
        mine, theirs = r.get("distance_per_step_last_fifth"), random.get((base, r["seed"]))
        r["ratio_to_random"] = mine / theirs if (r["status"] == "ok" and mine is not None and theirs) else None
        out.append(r)
    return out


def _meta(sweep: Sweep, out: Path, where: str, n_workers: int | None) -> dict[str, Any]:
    """What ``sweep.json`` says; ``started`` is kept from an earlier run of the same sweep file into ``out``."""
    started = _now()
    try:
        before = json.loads((out / "sweep.json").read_text(encoding="utf-8"))
        if before.get("sweep_file") == str(sweep.path.resolve()) and isinstance(before.get("started"), str):
            started = before["started"]
    except (OSError, ValueError, AttributeError):
        pass
    return {
        "name": sweep.name,
        "sweep_file": str(sweep.path.resolve()),
        "started": started,
        "finished": None,
        "seeds": sweep.seeds,
        "steps": sweep.steps,
        "window": sweep.window(),
        "workers": n_workers,
        "scheduler": where,
        "cases": [
            {
                "case": c.name,
                "baseline": c.baseline,
                "scenario": str(c.source),
                "overrides": c.overrides,
                "steps": c.steps(sweep.steps),
                "random": c.random,
            }
            for c in sweep.cases
        ],
    }


def _now() -> str:
    return datetime.datetime.now().isoformat(timespec="seconds")


def _write_json(path: Path, data: dict[str, Any]) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=2, default=str) + "\n", encoding="utf-8")
    tmp.replace(path)


def _bar(sweep: Sweep, total: int, done: int, runs_done: int, runs: int, enabled: bool):
    from tqdm import tqdm

    bar = tqdm(
        total=total,
        initial=done,
        desc=f"sweep {sweep.name}",
        unit="step",
        disable=not enabled,
        dynamic_ncols=True,
        mininterval=REFRESH,
    )
    bar.set_postfix_str(f"runs {runs_done}/{runs}", refresh=False)
    return bar
