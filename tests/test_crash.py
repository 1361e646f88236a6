"""Crash safety: ``astrobaby run`` killed with SIGKILL at random moments, fresh and resumed (issue 16,
point 8).

Each kill during the steps: ``summary.json`` says the run was ``running`` (nothing after the kill
could say more), the knowledge base passes SQLite's ``integrity_check``, ``episodes.csv`` holds whole
rows numbered on from where the run began (0, or the episode the run it resumed was cut at) with no
gap and no duplicate, and agrees with the run state the knowledge base keeps: that of an episode's end in
the file, the last one due (``checkpoint_every``) before the kill.  A kill after the steps (while the results are written)
leaves the files of a run that ended.  ``--resume`` from the killed folder starts and finishes, into
another folder and into the folder itself."""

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

from astrobaby.cosim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
KILLS = 10  # half of them during a resumed run
EVERY = load_scenario(SCENARIO).spec.checkpoint_every  # steps between the run states kept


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


def kept(out: Path) -> dict | None:
    """The run state the knowledge base in ``out`` keeps (None: none yet, or no knowledge base: a run
    killed while its components were still being set up), after its integrity check."""
    if not (out / "kb.sqlite").is_file():
        return None
    kb = sqlite3.connect(f"file:{out / 'kb.sqlite'}?mode=ro", uri=True)
    try:
        assert kb.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
        row = kb.execute("SELECT value FROM meta WHERE key = 'run_state'").fetchone()
    finally:
        kb.close()
    return None if row is None else json.loads(row[0])


def begins(record: dict | None) -> tuple[int, int]:
    """The episode and the step after those ``record`` has seen."""
    return (0, 0) if record is None else (record["episodes"]["episode"], record["step"])


def resumed_from(source: Path) -> tuple[int, int]:
    """The episode and the step of the first row of a run resumed from ``source``: those after the
    record's, or its last episode when ``source``'s ``episodes.csv`` lacks it (the resumed run writes it)."""
    record = kept(source)
    path = source / "episodes.csv"
    numbers = [int(r["episode"]) for r in csv.DictReader(path.read_text().splitlines())] if path.is_file() else []
    last = record and record["episodes"]["last"]
    if last and (not numbers or numbers[-1] < last["episode"]):
        return last["episode"], last["start_step"]
    return begins(record)


def check_episodes(out: Path, first: tuple[int, int], killed: bool = True) -> None:
    """``episodes.csv`` in ``out``: whole rows from episode and step ``first`` on, with no gap and no
    duplicate.  When the run ended, the knowledge base's run state says it goes on at the run's last
    step (the episode in progress is lost).  When it was killed, the state is that of an episode's
    end in the file: the state is kept at the run's first episode's end, then at the first one at
    least ``checkpoint_every`` steps after the last, each time before the episode's row is written --
    so no row ends that far after the state's step, and a kill between the commit and the row's write
    leaves that row to the record."""
    text = (out / "episodes.csv").read_text() if (out / "episodes.csv").is_file() else ""
    rows = list(csv.DictReader(text.splitlines()))
    assert not rows or text.endswith("\n")  # whole rows only
    assert [int(r["episode"]) for r in rows] == list(range(first[0], first[0] + len(rows)))
    ends = [first[1]]  # the step after each row, the first's start first
    for r in rows:  # no gap, no duplicate
        assert int(r["start_step"]) == ends[-1]
        ends.append(ends[-1] + int(r["steps"]))
    record = kept(out)
    episode, step = begins(record)
    if not killed:
        assert episode == first[0] + len(rows)
        assert step == json.loads((out / "summary.json").read_text())["steps"] >= ends[-1]
        return
    if episode == first[0] + len(rows) + 1:  # killed after the commit, before the row's write
        last = record["episodes"]["last"]  # ... which the record holds: the run resumed from it writes it
        assert (last["episode"], last["start_step"]) == (episode - 1, ends[-1])
        assert step == ends[-1] + last["steps"]
        return
    cut = episode - first[0]  # the rows before the record's episode
    assert min(1, len(rows)) <= cut <= len(rows)  # the first episode's end keeps one
    assert step == ends[cut]
    assert all(end - step < EVERY for end in ends[cut + 1 :])  # ... and the next, once due


def test_a_run_killed_at_random_moments_leaves_a_sound_knowledge_base_and_resumes(tmp_path):
    rng = random.Random(16)
    killed, source, first = 0, None, (0, 0)
    sound = None  # the last run that left a knowledge base, and where its rows began
    for n in range(KILLS):
        out = tmp_path / f"run{n}"
        resume = source if n % 2 and source is not None else None  # fresh, then a resume of it, and so on
        first = resumed_from(resume) if resume else (0, 0)
        cut = kill_under_way(start(out, resume), out, rng.uniform(0.2, 2.0))
        # a kill can land after the steps ended, while the results are written: the summary then says
        # how the run ended, and the run is checked as one that ended
        if cut and json.loads((out / "summary.json").read_text())["status"] == "running":
            killed += 1
            check_episodes(out, first)
        else:
            check_episodes(out, first, killed=False)
        source = out
        if not (out / "kb.sqlite").is_file():  # killed before the learner opened its knowledge: no rows either,
            assert not (out / "episodes.csv").is_file() or not (out / "episodes.csv").read_text().strip()
            refused = subprocess.run(  # ... and nothing to resume, which --resume says in one line
                [sys.executable, "-m", "astrobaby", "run", str(SCENARIO), "--resume", str(out), "-o", str(out) + "-r"],
                capture_output=True,
                text=True,
                cwd=ROOT,
                timeout=120,
            )
            assert refused.returncode == 2 and "no kb.sqlite there" in refused.stderr, refused.stderr
            source = None  # the next run starts afresh
        else:
            sound = (out, first)
    assert killed >= KILLS - 2  # a kill that came after the run ended is not a test of anything
    source, first = sound
    assert_resumes(source, tmp_path / "last", 50)
    check_episodes(tmp_path / "last", resumed_from(source), killed=False)
    assert_resumes(source, source, 50)  # in place: the rows after the cut removed, the new ones appended
    check_episodes(source, first, killed=False)


def test_a_knowledge_base_appears_whole_or_not_at_all(tmp_path, monkeypatch):
    """A new knowledge base, and the copy a resumed run takes of an earlier one, are made beside their place and
    renamed into it: a run that dies before the rename (here: the rename itself fails) leaves no ``kb.sqlite``,
    never one without its tables (a kill once landed there: the file had no ``meta``)."""
    from astrobaby.controller import kbfiles, knowledge

    def killed(*_):
        raise SystemExit("killed")

    def dies(make) -> None:
        with monkeypatch.context() as m:
            m.setattr(knowledge.os, "replace", killed)  # the module os, as kbfiles sees it too
            try:
                make()
            except SystemExit:
                return
        raise AssertionError("the knowledge base was not renamed into place")

    path = tmp_path / "run" / "kb.sqlite"
    dies(lambda: knowledge.KnowledgeBase(path, fresh=True))
    assert not path.exists()
    kb = knowledge.KnowledgeBase(path, fresh=True)  # the leftover of the dead run is no obstacle
    kb.event(1, "level created", 1, None)
    kb.close()
    knowledge.check_file(path)
    assert sorted(p.name for p in path.parent.iterdir()) == ["kb.sqlite"]
    copy = tmp_path / "copy" / "kb.sqlite"
    dies(lambda: kbfiles.take_knowledge(path.parent, copy.parent, "kb.sqlite"))
    assert not copy.exists()
    kbfiles.take_knowledge(path.parent, copy.parent, "kb.sqlite")
    knowledge.check_file(copy)
    assert sorted(p.name for p in copy.parent.iterdir()) == ["kb.sqlite"]
    with sqlite3.connect(f"file:{copy}?mode=ro", uri=True) as db:
        assert db.execute("SELECT kind FROM events").fetchall() == [("level created",)]
