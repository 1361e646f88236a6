"""`astrobaby kb show` and the knowledge base it reads (controller/kbshow.py, controller/knowledge.py):
one numbering of the levels everywhere, counting from 1 -- levels, goal links, events and their
details, the learner's outputs; text printed as text; a finished run's knowledge base is one file."""

import csv
import json
import sqlite3
from pathlib import Path

import pytest

from astrobaby.controller.kbshow import show
from astrobaby.controller.knowledge import KnowledgeBase
from astrobaby.cosim.cli import main

ROOT = Path(__file__).resolve().parent.parent
SIDE_FILES = ("kb.sqlite-wal", "kb.sqlite-shm", "kb.sqlite-journal")


@pytest.fixture(scope="module")
def run_3d(quick_3d_run) -> Path:
    return quick_3d_run


def rows(path: Path, sql: str) -> list[tuple]:
    db = sqlite3.connect(f"file:{path}?immutable=1", uri=True)
    try:
        return db.execute(sql).fetchall()
    finally:
        db.close()


def events(kb: Path) -> list[dict]:
    return [
        {"step": s, "kind": k, "level": lv, **json.loads(d)}
        for s, k, lv, d in rows(kb, "SELECT step, kind, level, detail FROM events ORDER BY id")
    ]


def test_the_goal_links_are_the_goals_passed(run_3d):
    """Each goal link is a "goal passed" event's (coarse, level): both sub-goals come from level 1's plan."""
    kb = run_3d / "kb.sqlite"
    passed = {(e["coarse"], e["level"]) for e in events(kb) if e["kind"] == "goal passed"}
    links = set(rows(kb, "SELECT coarse, fine FROM goal_links"))
    assert passed == {(1, 2), (1, 3)}
    assert links == passed
    db = KnowledgeBase(kb, fresh=False, read_only=True)
    try:
        text = show(db)
    finally:
        db.close()
    assert "  level 1 -> level 2: make x1 = " in text and "  level 1 -> level 3: make x2 = " in text


def test_levels_count_from_1_in_the_knowledge_base_its_events_and_the_outputs(run_3d):
    kb = run_3d / "kb.sqlite"
    ids = {i for (i,) in rows(kb, "SELECT id FROM levels")}
    assert ids == {1, 2, 3}
    found = [e for e in events(kb) if e["kind"] == "feature found"]
    assert found and {e["level"] for e in found} == {1}  # level 1 generalized and holds the plan
    for e in events(kb):
        assert e["level"] in ids, e
        assert e.get("coarse", 1) in ids, e
    summary = json.loads((run_3d / "summary.json").read_text())
    assert [lv["id"] for lv in summary["components"]["learner"]["levels"]] == [1, 2, 3]
    assert {e["level"] for e in summary["components"]["learner"]["events"]} <= ids
    with open(run_3d / "signals.csv", newline="") as f:
        table = list(csv.DictReader(f))
    acting = {float(r["learner.acting_level"]) for r in table}
    commanding = {float(v) for r in table for k, v in r.items() if k.startswith("learner.command_levels[")}
    assert 0.0 not in acting | commanding and {1.0, 2.0, 3.0} <= commanding
    assert acting | commanding <= {-1.0, 1.0, 2.0, 3.0}


def test_kb_show_prints_its_text_as_text(run_3d, capsys):
    assert main(["kb", "show", str(run_3d / "kb.sqlite"), "--top", "1"]) == 0
    out = capsys.readouterr().out
    assert "\\u" not in out
    assert "feature found (level 1)" in out and "±" in out


def test_an_events_detail_is_shown_with_its_own_characters(tmp_path):
    """Written now, or escaped by an earlier astrobaby (JSON's \\u00b1): shown as ``±``."""
    kb = KnowledgeBase(tmp_path / "kb.sqlite", fresh=True)
    kb.event(5, "level created", 2, None, goal="make x1 = 0 (±0.5)")
    kb.db.execute(
        "INSERT INTO events (step, kind, level, schema, detail) VALUES (6, 'goal passed', 2, NULL, ?)",
        ('{"coarse": 1, "goal": "make x1 = 0 (\\u00b10.5)"}',),
    )
    kb.close()
    assert '"make x1 = 0 (±0.5)"' in rows(tmp_path / "kb.sqlite", "SELECT detail FROM events WHERE step=5")[0][0]
    kb = KnowledgeBase(tmp_path / "kb.sqlite", fresh=False, read_only=True)
    try:
        text = show(kb)
    finally:
        kb.close()
    assert 'step       5: level created (level 2) {"goal": "make x1 = 0 (±0.5)"}' in text
    assert 'step       6: goal passed (level 2) {"coarse": 1, "goal": "make x1 = 0 (±0.5)"}' in text
    assert not [f for f in SIDE_FILES if (tmp_path / f).exists()]


def test_a_levels_many_channel_choices_are_folded_and_all_shows_them(tmp_path, capsys):
    """A level whose channels flap: its first and last two `channels chosen` events, one line for the rest
    (how many, over which steps); another level's few and every other event shown whole; --all, all."""
    kb = KnowledgeBase(tmp_path / "kb.sqlite", fresh=True)
    for step in range(10, 110, 10):
        kb.event(step, "channels chosen", 2, None, channels=[step % 3], relevance=[1.0, 2.0, 3.0])
    kb.event(55, "channels chosen", 3, None, channels=[1], relevance=[0.0, 4.0, 0.0])
    kb.event(56, "channel dropped", 2, None, channel=1)
    kb.close()
    kb = KnowledgeBase(tmp_path / "kb.sqlite", fresh=False, read_only=True)
    try:
        text = show(kb)
    finally:
        kb.close()
    shown = [line.split(":")[0].split()[-1] for line in text.splitlines() if "channels chosen (level 2) {" in line]
    assert shown == ["10", "20", "90", "100"]
    assert "6 more channels chosen (level 2), steps 30–80 (--all shows them)" in text
    assert "step      55: channels chosen (level 3)" in text and "step      56: channel dropped (level 2)" in text
    assert main(["kb", "show", str(tmp_path / "kb.sqlite"), "--all"]) == 0
    out = capsys.readouterr().out
    assert out.count("channels chosen (level 2)") == 10 and "more channels chosen" not in out


def test_a_finished_run_is_one_file_and_kb_show_leaves_it_so(run_3d, capsys):
    assert not [f for f in SIDE_FILES if (run_3d / f).exists()]
    assert main(["kb", "show", str(run_3d / "kb.sqlite"), "--top", "1"]) == 0
    capsys.readouterr()
    assert not [f for f in SIDE_FILES if (run_3d / f).exists()]
    assert (run_3d / "kb.sqlite").read_bytes()[18:20] == b"\x02\x02"  # still a WAL database (file format 2)


FAILING = """\
name: failing
seed: 1
step: 0.2
stop: {steps: 400}
order: [learner, integ]
components:
  integ:
    type: test-integrator
    parameters: {nan_at: 30.0}
  learner:
    type: schema-learner
    parameters: {percept_size: 1, action_size: 1, perception: {calibration_steps: 10}}
connections:
  - learner.percept[0] <- integ.x
  - learner.goal <- integ.x
  - integ.u <- learner.action[0]
episodes:
  component: integ
  notify: [learner]
  reset: {x0: {low: -1, high: 1}}
  max_steps: 40
  log: {n_schemata: learner.n_schemata}
"""


def test_a_run_that_fails_mid_run_leaves_its_knowledge_base_one_file(tmp_path, capsys):
    scenario = tmp_path / "failing.yaml"
    scenario.write_text(FAILING)
    out = tmp_path / "run"
    assert main(["run", str(scenario), "-o", str(out), "--no-progress"]) == 2
    assert "integ.x is not finite" in capsys.readouterr().err
    assert (out / "figures" / "schemata.png").is_file()  # drawn from the knowledge base's events
    assert not [f for f in SIDE_FILES if (out / f).exists()]
    step = json.loads(dict(rows(out / "kb.sqlite", "SELECT key, value FROM meta"))["step"])
    assert step >= json.loads((out / "summary.json").read_text())["steps"] > 120  # saved when it failed
