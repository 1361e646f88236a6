"""The plan judged (controller/verdict.py, the paper's case 1): a plan whose pursuit leaves the
creator's learning curve where the random moves had it is dropped, once judged; one that improves it
is kept, and never judged again."""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import numpy as np
import pytest
import yaml
from runs import rewritten, rows, run

from astrobaby.analysis.runs import read_events
from astrobaby.controller.events import Events
from astrobaby.controller.experience import Trials
from astrobaby.controller.knowledge import KnowledgeBase
from astrobaby.controller.parameters import GeneralizationParams
from astrobaby.controller.store import _save_trials
from astrobaby.controller.verdict import Verdict
from astrobaby.cosim.params import ParameterError, validate

ROOT = Path(__file__).resolve().parent.parent
CASE1 = ROOT / "scenarios" / "paper_3d_case1.yaml"


def episodes(v: Verdict, values: list[float], planned: int | None, steps: int = 100) -> list:
    """Episodes of ``steps`` steps whose creator's cost at the first step gives each of ``values``."""
    out = []
    for value in values:
        for k in range(steps):
            v.observe(value * steps if k == 0 else 0.0)
        out.append(v.episode_end(planned))
    return out


def verdict(**p) -> tuple[Verdict, list]:
    events = Events(lambda: 0)
    return Verdict(GeneralizationParams(**p), events), events.items


def test_a_plan_that_leaves_the_learning_curve_where_it_was_is_dropped_once_judged():
    v, said = verdict(judge_after=30, judge_window=10, judge_margin=0.25)
    assert episodes(v, [0.03] * 5, None) == [None] * 5
    judged = episodes(v, [0.03] * 20 + [0.037] * 10, 1)
    assert judged == [None] * 29 + [True]  # 0.037 ≤ 1.25 × 0.03
    assert said[-1]["kind"] == "plan judged" and not said[-1]["kept"]
    assert said[-1]["before"] == pytest.approx(0.03) and said[-1]["after"] == pytest.approx(0.037)
    v.dropped(159)
    assert v.min_schemata == 2 * 3000  # at least twice min_schemata
    v.dropped(7000)
    assert v.min_schemata == 14000  # twice the live schemata


def test_a_plan_that_improves_the_learning_curve_is_kept_and_never_judged_again():
    v, said = verdict(judge_after=30)
    episodes(v, [0.03] * 4, None)
    judged = episodes(v, [0.03] * 20 + [0.039] * 10 + [0.0] * 40, 2)  # 0.039 > 1.25 × 0.03
    assert judged[29] is False and judged.count(False) == 1 and judged.count(True) == 0
    assert [e["kind"] for e in said] == ["plan judged"] and said[0]["kept"] and said[0]["level"] == 2


def test_without_episodes_before_the_plan_its_first_window_is_the_measure():
    v, _ = verdict(judge_after=12, judge_window=4)
    assert episodes(v, [0.05] * 4 + [0.03] * 4 + [0.06] * 4, 1)[-1] is True  # 0.06 ≤ 1.25 × 0.05
    v, _ = verdict(judge_after=12, judge_window=4)
    assert episodes(v, [0.04] * 8 + [0.06] * 4, 1)[-1] is False


def test_never_judged_by_default_and_its_record_round_trips():
    v, _ = verdict()  # judge_after null
    assert set(episodes(v, [0.03] * 50, 1)) == {None}
    v, _ = verdict(judge_after=30)
    episodes(v, [0.02, 0.03], None)
    episodes(v, [0.04] * 7, 1)
    for _ in range(13):
        v.observe(2.5)
    w, _ = verdict(judge_after=30)
    w.load(json.loads(json.dumps(v.records())), True)  # through the knowledge base's JSON
    assert w.records() == v.records()
    assert episodes(w, [0.05] * 30, 1) == episodes(v, [0.05] * 30, 1)


def test_a_plan_from_a_knowledge_base_that_kept_no_judgement_is_not_judged():
    """A knowledge base written before plans were judged: its plan was made long ago (the episodes since
    then are not the ones after it), so it counts as judged and kept."""
    v, said = verdict(judge_after=30)
    v.load(None, True)
    assert set(episodes(v, [0.03] * 40, 1)) == {None} and not said
    v.load(None, False)
    episodes(v, [0.03] * 3, None)
    assert episodes(v, [0.03] * 30, 1)[-1] is True  # a plan made after it is judged


def test_a_judgement_window_longer_than_its_wait_is_refused():
    with pytest.raises(ParameterError, match="judge_window must be <= judge_after"):
        validate(GeneralizationParams, {"judge_after": 5, "judge_window": 10})


def events(folder: Path, *kinds: str) -> list[dict]:
    return [e for e in read_events(folder / "kb.sqlite") if e["kind"] in kinds]


#: case 1, seed 1, judged after 10 episodes over 5 (the defaults' 30 and 10 judge it at step 11 855): the plan of step
#: 300 judged at step 4 000, another passed at 4 300; CUT: an episode's end before the judgement
STEPS, CUT = 4800, 3600


@pytest.fixture(scope="module")
def case1(tmp_path_factory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("case1")
    spec = yaml.safe_load(CASE1.read_text())
    spec["components"]["learner"]["parameters"]["generalization"].update({"judge_after": 10, "judge_window": 5})
    scenario = folder / "case1.yaml"
    scenario.write_text(yaml.safe_dump(spec, sort_keys=False))  # key order kept: it orders the episodes' draws
    run(scenario, folder / "run", STEPS)
    return scenario, folder / "run"


def test_case_1_drops_the_plan_of_its_first_100_schemata_and_finds_another(case1):
    """From its first 100 baby schemata (step 300) case 1 aims at a distance of 32 m and an angle of 0.93
    rad; after episodes as slow as the random moves the plan goes with its three levels, and the
    creator's level collects baby schemata until it holds twice as many, then passes another goal."""
    _, case1 = case1
    found = events(case1, "goal passed", "plan judged", "plan dropped")
    first = [e for e in found if e["kind"] == "goal passed" and e["step"] == 300]
    judged = next(e for e in found if e["kind"] == "plan judged")
    dropped = next(e for e in found if e["kind"] == "plan dropped")
    assert len(first) == 3 and not judged["kept"] and judged["after"] <= 1.25 * judged["before"]
    assert dropped["step"] == judged["step"] and dropped["levels"] == [e["level"] for e in first]
    again = [e for e in found if e["kind"] == "goal passed" and e["step"] > dropped["step"]]
    assert again and {e["goal"] for e in again}.isdisjoint(e["goal"] for e in first)
    db = sqlite3.connect(case1 / "kb.sqlite")
    try:
        levels = {lv for (lv,) in db.execute("SELECT id FROM levels")}
        kept = {lv for (lv,) in db.execute("SELECT DISTINCT level FROM schemata")}
        alive = db.execute("SELECT COUNT(*) FROM schemata WHERE killed = 0").fetchone()[0]
    finally:
        db.close()
    assert levels == {1} | {e["level"] for e in again} and kept <= levels  # the dropped levels and their schemata
    summary = json.loads((case1 / "summary.json").read_text())["components"]["learner"]
    assert summary["schemata"] == alive
    n_levels = [float(r["learner.n_levels"]) for r in rows(case1 / "signals.csv")]
    assert 1.0 in n_levels[n_levels.index(4.0) :]  # the chain was one level again


def test_a_run_cut_before_the_judgement_resumes_to_the_same_drop(case1, tmp_path):
    scenario, case1 = case1
    out = tmp_path / "cut"
    run(scenario, out, CUT)
    assert not events(out, "plan judged")
    run(scenario, out, STEPS - CUT, "--resume", str(out))
    for name in ("episodes.csv", "signals.csv"):
        assert (out / name).read_bytes() == (case1 / name).read_bytes()
    assert events(out, "plan judged", "plan dropped") == events(case1, "plan judged", "plan dropped")


def test_the_trials_started_over_by_a_drop_replace_every_trial_the_knowledge_base_kept(tmp_path):
    """A drop starts the recent trials over (numbered from 1 again): the next snapshot of the whole chain
    keeps those alone, not also the older ones under higher numbers, which a resumed run would replay."""
    kb = KnowledgeBase(tmp_path / "kb.sqlite", fresh=True)
    trial = (np.zeros(3), np.ones(3), [0, 1, 2, 3], np.zeros(4, dtype=bool))
    before, after = Trials(10), Trials(10)
    for _ in range(7):
        before.append(trial)
    after.append(None)
    after.append(trial)
    _save_trials(kb, before, whole=True)
    _save_trials(kb, after, whole=True)  # the chain changed with the drop: the whole chain is written
    kb.commit()
    assert [seq for (seq,) in kb.db.execute("SELECT seq FROM trials ORDER BY seq")] == [1, 2]
    kb.close()


def test_a_knowledge_base_written_along_its_plans_and_a_drop_holds_what_one_snapshot_does(case1, tmp_path):
    """Case 1's levels made (three at step 300, two at 4300) and dropped (step 4000): no dropped level's
    rows left, none missed."""
    scenario, case1 = case1
    assert {e["kind"] for e in events(case1, "plan dropped", "goal passed")} == {"plan dropped", "goal passed"}
    rewritten(scenario, case1, tmp_path)
