"""SIGINT and SIGTERM stop a run between steps: the knowledge base committed, ``status: interrupted``,
one line, exit 130 / 143 (issue 16, point 2)."""

from __future__ import annotations

import csv
import json
import os
import signal
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from astrobaby.cosim.execution import Execution
from astrobaby.cosim.run import STOP_SIGNALS, stop_on_signals

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "beacon_planar.yaml"


def astrobaby(*args: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "astrobaby", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    )


def wait_for_episodes(out: Path, n: int, proc: subprocess.Popen, timeout: float = 120.0) -> None:
    """Until ``episodes.csv`` holds ``n`` finished episodes (the run is well under way)."""
    end = time.monotonic() + timeout
    path = out / "episodes.csv"
    while time.monotonic() < end:
        assert proc.poll() is None, proc.communicate()
        if path.is_file() and len(path.read_text().splitlines()) > n:
            return
        time.sleep(0.1)
    raise AssertionError(f"no {n} episodes in {timeout} s")


@pytest.mark.parametrize(("sig", "code"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_stops_the_run_between_steps_and_it_says_so(tmp_path, sig, code):
    out = tmp_path / "run"
    proc = astrobaby("run", str(SCENARIO), "--no-progress", "-o", str(out))
    wait_for_episodes(out, 2, proc)
    assert json.loads((out / "summary.json").read_text())["status"] == "running"  # written at the start
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == code
    assert stdout == ""
    assert stderr.count("\n") == 1 and stderr.startswith(f"astrobaby: interrupted by {sig.name} at step "), stderr

    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted"
    assert summary["interrupted"]["signal"] == sig.name
    assert summary["interrupted"]["step"] == summary["steps"] > 0
    assert summary["interrupted"]["time"] == pytest.approx(summary["steps"] * summary["step_size"])
    assert "results" not in summary  # no figures drawn
    assert not list(out.glob("*.png")) and not list(out.glob("*.svg"))

    with open(out / "episodes.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == summary["episodes"] >= 2
    assert [int(r["episode"]) for r in rows] == list(range(len(rows)))
    for before, after in zip(rows, rows[1:]):  # no gap, no duplicate
        assert int(after["start_step"]) == int(before["start_step"]) + int(before["steps"])
    kb = sqlite3.connect(f"file:{out / 'kb.sqlite'}?mode=ro", uri=True)
    try:
        assert kb.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
        kb_step = int(kb.execute("SELECT value FROM meta WHERE key = 'step'").fetchone()[0])
    finally:
        kb.close()
    assert kb_step == summary["steps"]  # committed when the learner terminated, at the last step
    assert int(rows[-1]["start_step"]) + int(rows[-1]["steps"]) <= kb_step

    assert_resumes(out, tmp_path / "resumed", 20)


def assert_resumes(source: Path, out: Path, steps: int) -> None:
    """``astrobaby run --resume source`` into ``out`` runs ``steps`` steps and ends ok."""
    resumed = subprocess.run(
        [sys.executable, "-m", "astrobaby", "run", str(SCENARIO), "--no-progress", "--steps", str(steps)]
        + ["--resume", str(source), "-o", str(out)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert resumed.returncode == 0, resumed.stderr
    assert json.loads((out / "summary.json").read_text())["status"] == "ok"


class _Counting:
    """A stand-in algorithm: counts steps, asks ``execution`` to stop at step ``at``."""

    def __init__(self, at: int):
        self.at, self.execution, self.terminated = at, None, None
        self.system = type("S", (), {"slaves": {}})()

    def initialize(self, t: float) -> None: ...

    def do_step(self, t: float, dt: float, n: int) -> None:
        if n + 1 == self.at:
            self.execution.stop("test")


def test_a_stop_request_ends_the_run_after_the_step_in_progress():
    alg = _Counting(at=3)
    execution = Execution(alg, 0.1)
    alg.execution = execution
    assert execution.run(10) == 3
    assert execution.interrupted == "test"
    alg = _Counting(at=10)  # asked in the last step: the run is complete, not interrupted
    execution = Execution(alg, 0.1)
    alg.execution = execution
    assert execution.run(10) == 10 and execution.interrupted is None


def test_the_handlers_are_restored_and_a_second_signal_raises():
    before = [signal.getsignal(s) for s in STOP_SIGNALS]
    asked = []
    with pytest.raises(KeyboardInterrupt):
        with stop_on_signals(asked.append):
            assert [signal.getsignal(s) for s in STOP_SIGNALS] != before
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.01)
            assert asked == ["SIGTERM"]
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.01)
    assert [signal.getsignal(s) for s in STOP_SIGNALS] == before


def test_outside_the_main_thread_no_handler_is_installed():
    before = [signal.getsignal(s) for s in STOP_SIGNALS]
    seen = []

    def run():
        with stop_on_signals(print):
            seen.append([signal.getsignal(s) for s in STOP_SIGNALS])

    thread = threading.Thread(target=run)
    thread.start()
    thread.join()
    assert seen == [before]
