"""Crash safety: ``astrobaby run`` killed with SIGKILL at random moments, fresh and resumed (issue 16,
point 8, without the KB-episode cross-check, which needs the episode count kept in the KB).

Each time: ``summary.json`` says the run was ``running`` (nothing after the kill could say more), the
knowledge base passes SQLite's ``integrity_check``, ``episodes.csv`` holds whole rows numbered from 0
with no gap and no duplicate, and ``--resume`` from the killed folder starts and finishes."""

from __future__ import annotations

import csv
import json
import random
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

from test_interrupt import SCENARIO, assert_resumes

ROOT = Path(__file__).resolve().parents[1]
KILLS = 10  # half of them during a resumed run


def start(out: Path, resume: Path | None) -> subprocess.Popen:
    args = [sys.executable, "-m", "astrobaby", "run", str(SCENARIO), "--no-progress", "--steps", "6000"]
    args += ["-o", str(out)] + (["--resume", str(resume)] if resume else [])
    return subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, cwd=ROOT)


def kill_under_way(proc: subprocess.Popen, out: Path, delay: float) -> bool:
    """SIGKILL ``delay`` s after the run has begun stepping (its summary.json says running); False if it
    finished first."""
    end = time.monotonic() + 120
    while not (out / "summary.json").is_file():
        assert proc.poll() is None, proc.communicate()[1]
        assert time.monotonic() < end, "the run never started"
        time.sleep(0.02)
    time.sleep(delay)
    if proc.poll() is not None:
        return False
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    return True


def check_killed(out: Path) -> None:
    assert json.loads((out / "summary.json").read_text())["status"] == "running"
    kb = sqlite3.connect(f"file:{out / 'kb.sqlite'}?mode=ro", uri=True)
    try:
        assert kb.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
    finally:
        kb.close()
    if (out / "episodes.csv").is_file():
        text = (out / "episodes.csv").read_text()
        rows = list(csv.DictReader(text.splitlines()))
        assert not rows or text.endswith("\n")  # whole rows only
        assert [int(r["episode"]) for r in rows] == list(range(len(rows)))
        for before, after in zip(rows, rows[1:]):  # no gap, no duplicate
            assert int(after["start_step"]) == int(before["start_step"]) + int(before["steps"])


def test_a_run_killed_at_random_moments_leaves_a_sound_knowledge_base_and_resumes(tmp_path):
    rng = random.Random(16)
    killed, source = 0, None
    for n in range(KILLS):
        out = tmp_path / f"run{n}"
        resume = source if n % 2 else None  # fresh, then a resume of it, and so on
        if kill_under_way(start(out, resume), out, rng.uniform(0.2, 2.0)):
            killed += 1
            check_killed(out)
        source = out
    assert killed >= KILLS - 2  # a kill that came after the run ended is not a test of anything
    assert_resumes(source, tmp_path / "last", 50)
