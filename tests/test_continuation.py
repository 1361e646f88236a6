"""A resumed run continues the one it resumes: N steps and a resume for M more give the rows of one
run of N + M when the cut falls at an episode's end; in its own folder it appends (the rows after
the cut removed first); files kept before runs kept their state still resume, with a note."""

from __future__ import annotations

import csv
import json
import sqlite3
from pathlib import Path

import pytest
import yaml
from policies import with_defaults
from runs import rewritten

from astrobaby.analysis.runs import read_events
from astrobaby.controller.knowledge import KnowledgeBase
from astrobaby.cosim.cli import main
from astrobaby.cosim.run import run_scenario
from astrobaby.cosim.scenario import scenario_from_text

ROOT = Path(__file__).resolve().parent.parent
PLANAR = ROOT / "scenarios" / "beacon_planar.yaml"
CUT = 865  # beacon_planar, seed 1: episode 2 reaches the beacon and ends at step 865
TOTAL = 1700


def run(out: Path, steps: int, *more: str, scenario: Path = PLANAR) -> int:
    return main(["run", str(scenario), "-o", str(out), "--steps", str(steps), "--no-progress", *more])


def rows(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def kb_meta(folder: Path) -> dict:
    kb = KnowledgeBase(folder / "kb.sqlite", fresh=False, read_only=True)
    try:
        return kb.meta()
    finally:
        kb.close()


@pytest.fixture(scope="module")
def whole(tmp_path_factory) -> Path:
    """One run of TOTAL steps."""
    out = tmp_path_factory.mktemp("whole") / "run"
    assert run(out, TOTAL) == 0
    assert CUT in {int(r["start_step"]) for r in rows(out / "episodes.csv")}  # the cut is an episode's end
    return out


def test_a_run_cut_at_an_episode_end_and_resumed_in_its_folder_gives_the_rows_of_one_run(whole, tmp_path, capsys):
    out = tmp_path / "cut"
    assert run(out, CUT) == 0
    assert max(int(r["episode"]) for r in rows(out / "episodes.csv")) == 1  # episode 2 ended at the last step
    state = kb_meta(out)["run_state"]
    assert state["step"] == CUT and state["episodes"]["episode"] == 3 and state["episodes"]["last"]["episode"] == 2
    assert set(state["components"]) == {"robot"} and kb_meta(out)["signal_rng"]["bit_generator"] == "PCG64"
    # a run killed after its last record leaves rows beyond it, the last one cut short: they go
    after = (whole / "signals.csv").read_text().splitlines(keepends=True)[CUT + 2 : CUT + 40]
    with open(out / "signals.csv", "a") as f:
        f.write("".join(after) + after[0][:7])
    capsys.readouterr()
    assert run(out, TOTAL - CUT, "--resume", str(out)) == 0
    assert capsys.readouterr().out.startswith(f"{TOTAL - CUT} steps from step {CUT} in ")
    assert (out / "episodes.csv").read_bytes() == (whole / "episodes.csv").read_bytes()
    assert (out / "signals.csv").read_bytes() == (whole / "signals.csv").read_bytes()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["first_step"] == CUT and summary["steps"] == TOTAL and summary["status"] == "ok"
    assert kb_meta(out)["step"] == kb_meta(whole)["step"] == TOTAL


def test_resumed_into_another_folder_its_rows_follow_those_of_the_run_it_resumes(whole, tmp_path):
    first, second = tmp_path / "first", tmp_path / "second"
    assert run(first, CUT) == 0
    assert run(second, TOTAL - CUT, "--resume", str(first)) == 0
    episodes = (second / "episodes.csv").read_text().splitlines(keepends=True)
    assert episodes[1].startswith(f"2,800,{CUT - 800},1,")  # the episode the cut ended, which the first did not write
    assert (first / "episodes.csv").read_text() + "".join(episodes[1:]) == (whole / "episodes.csv").read_text()
    signals = (second / "signals.csv").read_text().splitlines(keepends=True)
    assert (first / "signals.csv").read_text() + "".join(signals[1:]) == (whole / "signals.csv").read_text()
    assert kb_meta(first)["step"] == CUT  # the source is not touched


def test_a_run_cut_within_an_episode_loses_that_episode_and_goes_on_from_the_cut(tmp_path):
    out = tmp_path / "run"
    assert run(out, 1000) == 0  # episode 3 began at 865: cut short
    assert run(out, 500, "--resume", str(out)) == 0
    got = rows(out / "episodes.csv")
    assert [int(r["episode"]) for r in got] == list(range(len(got)))
    at = [int(r["start_step"]) for r in got].index(1000)
    assert got[at]["episode"] == "3" and int(got[at - 1]["start_step"]) + int(got[at - 1]["steps"]) == CUT
    assert kb_meta(out)["step"] == kb_meta(out)["run_state"]["step"] == 1500


def test_files_kept_before_runs_kept_their_state_still_resume_with_a_note(tmp_path, capsys):
    old, out = tmp_path / "old", tmp_path / "new"
    assert run(old, CUT) == 0
    db = sqlite3.connect(old / "kb.sqlite")
    db.execute("DELETE FROM meta WHERE key IN ('run_state', 'signal_rng')")
    db.commit()
    db.close()
    capsys.readouterr()
    assert run(out, 500, "--resume", str(old)) == 0
    err = capsys.readouterr().err
    assert err == (
        f"astrobaby: note: --resume {old}: its files keep no run state (kept before runs were): the knowledge "
        "continues, the episodes, steps and random streams start again\n"
    )
    assert rows(out / "episodes.csv")[0]["start_step"] == "0"
    assert kb_meta(out)["step"] == CUT + 500  # the learner's own count goes on
    assert json.loads((out / "summary.json").read_text())["first_step"] is None


@pytest.mark.parametrize(
    "state, message",
    [
        ('"garbage"', "the run state its files keep is not readable (not a run state of format 1)"),
        ('{"format": 1, "step": -5, "components": {}}', "the run state its files keep is not readable (step -5)"),
        ('{"format": 1, "step": 2147483000, "components": {}, "episodes": null}', "pass 2147483647"),
    ],
)
def test_a_run_state_that_cannot_be_continued_is_one_line(tmp_path, capsys, state, message):
    old = tmp_path / "old"
    assert run(old, 50) == 0
    db = sqlite3.connect(old / "kb.sqlite")
    db.execute("INSERT OR REPLACE INTO meta VALUES ('run_state', ?)", (state,))
    db.commit()
    db.close()
    before = (old / "episodes.csv").read_bytes(), (old / "signals.csv").read_bytes()
    capsys.readouterr()
    assert run(old, 1000, "--resume", str(old)) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"--resume {old}: " in err and message in err, err
    assert ((old / "episodes.csv").read_bytes(), (old / "signals.csv").read_bytes()) == before


def test_a_folder_whose_files_have_other_columns_is_not_appended_to(tmp_path, capsys):
    out = tmp_path / "run"
    assert run(out, CUT) == 0
    other = tmp_path / "other.yaml"
    other.write_text(PLANAR.read_text().replace("record: [robot.distance, ", "record: ["))
    before = (out / "signals.csv").read_bytes()
    capsys.readouterr()
    assert run(out, 100, "--resume", str(out), scenario=other) == 2
    err = capsys.readouterr().err
    assert (
        err
        == f"astrobaby: error: {out / 'signals.csv'}: its columns are not this run's; it cannot be continued (give another -o)\n"
    )
    assert (out / "signals.csv").read_bytes() == before


def test_the_learner_continues_exactly_after_its_goal_was_passed(tmp_path):
    """Cut at 6905 (an episode's end), after the first generalization made a second level."""
    whole, out = tmp_path / "whole", tmp_path / "cut"
    assert run(whole, 7200) == 0
    assert 6905 in {int(r["start_step"]) for r in rows(whole / "episodes.csv")}  # the cut is an episode's end
    assert run(out, 6905) == 0
    assert kb_meta(out)["next_level"] == 3  # two levels: the goal was passed
    assert run(out, 7200 - 6905, "--resume", str(out)) == 0
    assert (out / "episodes.csv").read_bytes() == (whole / "episodes.csv").read_bytes()
    assert (out / "signals.csv").read_bytes() == (whole / "signals.csv").read_bytes()


def test_a_knowledge_base_written_before_and_after_a_goal_passed_holds_what_one_snapshot_does(tmp_path):
    """beacon_planar.yaml: the creator's level is the actuator level (its schemata marked active) in the
    snapshots up to step 5 400, and a coarse level after the goal passed then."""
    assert run(tmp_path / "run", 7200) == 0
    assert [e["step"] for e in read_events(tmp_path / "run" / "kb.sqlite") if e["kind"] == "goal passed"] == [5400]
    rewritten(PLANAR, tmp_path / "run", tmp_path / "again")


BEACON = ROOT / "scenarios" / "beacon.yaml"


@pytest.mark.parametrize("cut", [4000, 8101])
def test_in_3d_the_learner_continues_exactly_before_and_after_its_goal_was_passed(tmp_path, cut):
    """beacon.yaml (seed 1, the defaults' generalization): the goal is passed at step 5 200.  Cut at 4000, the trials a new level
    replays must be kept; cut at 8101, the statistics of the random signal that attention reads and
    each level's warm-up count (both episode ends)."""
    whole, out = tmp_path / "whole", tmp_path / "cut"
    beacon = tmp_path / "beacon.yaml"  # the first generalization over the defaults' 3000 schemata
    beacon.write_text(with_defaults(BEACON.read_text(), "generalization"))
    assert run(whole, 9000, scenario=beacon) == 0
    assert {cut, 8101} <= {int(r["start_step"]) for r in rows(whole / "episodes.csv")}
    assert run(out, cut, scenario=beacon) == 0
    assert kb_meta(out)["next_level"] == (2 if cut < 5200 else 4)
    assert run(out, 9000 - cut, "--resume", str(out), scenario=beacon) == 0
    assert (out / "episodes.csv").read_bytes() == (whole / "episodes.csv").read_bytes()
    assert (out / "signals.csv").read_bytes() == (whole / "signals.csv").read_bytes()


def test_a_resume_refused_before_its_first_step_leaves_its_folder_as_it_was(tmp_path, capsys):
    """A damaged knowledge base refused when the learner reads it: exit 2, one line, and the folder it
    was to continue in keeps its summary.json and figures byte for byte."""
    out = tmp_path / "run"
    assert run(out, 1000) == 0
    db = sqlite3.connect(out / "kb.sqlite")
    db.execute("UPDATE meta SET value = '\"many\"' WHERE key = 'next_id'")
    db.commit()
    db.close()
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert any(p.suffix == ".png" for p in before)
    capsys.readouterr()
    assert run(out, 300, "--resume", str(out)) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "damaged" in err[0], err
    after = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert after == before


def scenario_every(every: int):
    """beacon_planar.yaml with ``checkpoint_every: every``."""
    data = yaml.safe_load(PLANAR.read_text(encoding="utf-8"))
    data["checkpoint_every"] = every
    return scenario_from_text(yaml.safe_dump(data, sort_keys=False), f"beacon_planar.yaml (every {every})")


@pytest.fixture(scope="module")
def checkpoints(tmp_path_factory) -> dict:
    """Runs of TOTAL steps with a record kept at every episode's end, and every 700 steps: the steps of
    the knowledge and of the record at each commit, and the run's folder."""
    out = {}
    real = KnowledgeBase.commit
    for every in (0, 700):
        commits = []

        def commit(kb, commits=commits):
            meta = kb.meta()  # what this commit makes durable (the connection sees its own writes)
            commits.append((meta.get("step"), (meta.get("run_state") or {}).get("step")))
            real(kb)

        folder = tmp_path_factory.mktemp(f"every{every}") / "run"
        with pytest.MonkeyPatch.context() as mp:
            mp.setattr(KnowledgeBase, "commit", commit)
            run_scenario(scenario_every(every), folder, steps=TOTAL, progress=False)
        out[every] = (commits, folder)
    return out


@pytest.mark.parametrize("every", [0, 700])
def test_the_knowledge_is_committed_with_the_run_record_at_the_episode_ends_checkpoint_every_asks(checkpoints, every):
    commits, folder = checkpoints[every]
    ends, due = [int(r["start_step"]) + int(r["steps"]) for r in rows(folder / "episodes.csv")], []
    for end in ends:  # the first episode's end, then the first one at least `every` steps after the last
        if not due or end - due[-1] >= every:
            due.append(end)
    assert len(ends) >= 4 and (every == 0 or len(due) < len(ends))  # some episode ends were skipped
    assert [knowledge for knowledge, _ in commits] == [record for _, record in commits]  # never apart
    assert [knowledge for knowledge, _ in commits] == due + [TOTAL]  # ... and the run's end


def test_how_often_the_record_is_kept_changes_no_result(checkpoints):
    (_, every), (_, some) = checkpoints[0], checkpoints[700]
    for name in ("episodes.csv", "signals.csv"):
        assert (every / name).read_bytes() == (some / name).read_bytes()
    tables = {}
    for folder in (every, some):
        db = sqlite3.connect(folder / "kb.sqlite")
        names = [t for (t,) in db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")]
        tables[folder] = {t: sorted(map(repr, db.execute(f"SELECT * FROM {t}"))) for t in names}
        db.close()
    assert tables[every] == tables[some]
