"""One run of a sweep, as a Dask task in a worker process: exactly what ``astrobaby run`` does.

The task gets the run's scenario as YAML text (:meth:`astrobaby.sweep.spec.Case.run_text`), writes
it as ``scenario.yaml`` into a fresh run folder, and runs it there with
:func:`astrobaby.cosim.run.run_scenario` -- so the folder is what ``astrobaby run
FOLDER/scenario.yaml -o FOLDER`` writes, plus that file.  The folder must be one the worker can
write: the sweep's folder on a path every worker shares (the local disk for a ``LocalCluster``).

While it runs, the task reports its steps every :data:`REPORT_EVERY` seconds as a Dask event
(topic :data:`TOPIC`: ``(run folder, steps done)``), which the client's progress bar adds up.
An error of the run is the task's result (``status: failed`` and the error's line), not an
exception: one failing run does not stop the others.
"""

from __future__ import annotations

import shutil
import time
from pathlib import Path
from typing import Any

from astrobaby.cosim.errors import AstrobabyError
from astrobaby.cosim.execution import Execution, Observer

__all__ = ["run_task", "TOPIC", "REPORT_EVERY", "error_line"]

TOPIC = "astrobaby-sweep-steps"
REPORT_EVERY = 0.5  # s


class _Report(Observer):
    """Sends ``(key, steps done)`` to the client now and then (nothing when not in a Dask worker)."""

    def __init__(self, key: str):
        self.key = key
        self.last = 0.0
        try:
            from distributed import get_worker

            self.worker = get_worker()
        except (ImportError, ValueError):  # called outside a worker (a test, a plain call)
            self.worker = None

    def step_complete(self, execution: Execution) -> None:
        if self.worker is None or execution.n % 50:
            return
        now = time.monotonic()
        if now - self.last >= REPORT_EVERY:
            self.last = now
            self.worker.log_event(TOPIC, (self.key, execution.n))


def error_line(exc: BaseException) -> str:
    """One line for an error: our errors say what and where themselves; others get their type."""
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    return text if isinstance(exc, AstrobabyError) and text else f"{type(exc).__name__}: {text}".rstrip(": ")


def run_task(folder: str, text: str, seed: int, steps: int | None) -> dict[str, Any]:
    """Run one sweep run into ``folder`` (made afresh) from the scenario YAML ``text``.

    Returns ``{"status": "ok" | "failed", "error": str | None, "figures": {...}}`` with the figures
    of :func:`astrobaby.sweep.tables.run_figures` (None when the run failed before writing any).
    """
    from astrobaby.cosim.run import run_scenario
    from astrobaby.cosim.scenario import load_scenario

    from .tables import run_figures

    out = Path(folder)
    if out.exists():  # a run killed half-way, or one of an earlier sweep file: redone from nothing
        shutil.rmtree(out)
    out.mkdir(parents=True)
    path = out / "scenario.yaml"
    path.write_text(text, encoding="utf-8")
    status, error = "ok", None
    scenario = None
    try:
        scenario = load_scenario(path)
        run_scenario(scenario, out, seed=seed, steps=steps, progress=False, observers=[_Report(folder)])
    except Exception as exc:
        status, error = "failed", error_line(exc)
    finally:
        if scenario is not None:
            scenario.cleanup()
    try:
        figures = run_figures(out) if (out / "summary.json").is_file() else None
    except AstrobabyError as exc:
        figures = None
        status, error = "failed", error or error_line(exc)
    return {"status": status, "error": error, "figures": figures}
