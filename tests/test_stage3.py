"""Stage 3 (the paper's Sec. III, controller/damping.py): once an attitude level's control is
bang-bang, its objective becomes the goal of a new level, which then acts inside its band.

One seed, a small budget: scenarios/beacon_stage3.yaml with the control judged over 500 rule
commands instead of 2000 and the defaults' first generalization, so that the level forms within STEPS."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from runs import rows, run

from astrobaby.analysis.analyze import stage3_settling
from astrobaby.analysis.runs import read_events
from astrobaby.cosim.cli import main
from astrobaby.sweep.tables import run_figures

ROOT = Path(__file__).resolve().parent.parent
STEPS = 20000  # the level forms at step 18 600 (2026-12-25)
PREFIX = "learner.command_levels["


def scenario(folder: Path, form: bool) -> Path:
    spec = yaml.safe_load((ROOT / "scenarios" / "beacon_stage3.yaml").read_text())
    learner = spec["components"]["learner"]["parameters"]
    learner.pop("generalization")  # the first generalization over the defaults' 3000 schemata, within STEPS
    learner["damping"] = {"form": form, "decisions": 500}
    path = folder / f"stage3_{form}.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))  # key order kept: it orders the episodes' draws
    return path


def events(run_dir: Path, kind: str) -> list[dict]:
    return [e for e in read_events(run_dir / "kb.sqlite") if e["kind"] == kind]


@pytest.fixture(scope="module")
def formed(tmp_path_factory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("stage3")
    run(scenario(folder, True), folder / "run", STEPS)
    return folder, folder / "run"


def test_a_bang_bang_level_passes_its_objective_to_a_new_level(formed, capsys):
    _, out = formed
    (event,) = events(out, "bang-bang goal passed")[:1]
    passed = events(out, "goal passed")
    assert passed and event["step"] > max(e["step"] for e in passed)  # after stages 1 and 2's goals
    coarse = next(e for e in passed if e["level"] == event["coarse"])  # an attitude level: "make xi = c"
    (i,) = event["channels"]
    assert coarse["goal"].startswith(f"make x{i} = ")
    assert event["goal"].startswith(f"make x{i} = ") and event["goal"].endswith(f" and dx{i} = 0")
    assert event["saturated"] >= 0.9
    levels = json.loads((out / "summary.json").read_text())["components"]["learner"]["levels"]
    assert {"id": event["level"], "within": event["coarse"]}.items() <= next(
        lv for lv in levels if lv["id"] == event["level"]
    ).items()
    capsys.readouterr()
    assert main(["kb", "show", str(out / "kb.sqlite")]) == 0
    shown = capsys.readouterr().out
    assert f"level {event['level']}: goal {event['goal'].split(' = ')[0]}" in shown
    assert f"stage 3: acts inside level {event['coarse']}'s band" in shown
    assert f"level {event['coarse']} -> level {event['level']}: " in shown  # the goal link


def test_the_new_level_acts_inside_the_band_and_changes_nothing_before(formed):
    """Its commands appear on its bang-bang level's channels once it is formed, never before; a run
    without stage 3 is the same run up to that step, and another one after."""
    folder, out = formed
    event = events(out, "bang-bang goal passed")[0]
    table = rows(out / "signals.csv")
    source = [
        {int(k[len(PREFIX) : -1]) for k, v in r.items() if k.startswith(PREFIX) and float(v) == event["level"]}
        for r in table
    ]
    steps = [round(float(r["time"]) / 0.2) for r in table]
    acting = [s for s, src in zip(steps, source) if src]
    assert acting and min(acting) > event["step"]
    assert len(acting) >= 3, len(acting)  # recorded every 5th step: it acts where its bang-bang level knows no rule
    levels = json.loads((out / "summary.json").read_text())["components"]["learner"]["levels"]
    commands = set(next(lv for lv in levels if lv["id"] == event["coarse"])["commands"])
    assert set().union(*source) == commands  # the channels of the level in whose band it acts
    run(scenario(folder, False), folder / "without", STEPS)
    assert not events(folder / "without", "bang-bang goal passed")
    first = next(s for s, a, b in zip(steps, table, rows(folder / "without" / "signals.csv")) if a != b)
    assert first >= event["step"]  # (from that step on, learner.n_levels counts it)


def test_a_resumed_learner_keeps_the_level_in_its_band(formed, tmp_path):
    """The knowledge base keeps which level a stage-3 level serves; a resumed run goes on with it (its
    commands keep coming) and forms no second one for the same level."""
    folder, out = formed
    event = events(out, "bang-bang goal passed")[0]
    path = scenario(folder, True)
    run(path, tmp_path / "resumed", 1500, "--resume", str(out))
    levels = json.loads((tmp_path / "resumed" / "summary.json").read_text())["components"]["learner"]["levels"]
    assert [lv.get("within") for lv in levels if lv["id"] == event["level"]] == [event["coarse"]]
    again = [e for e in events(tmp_path / "resumed", "bang-bang goal passed") if e["coarse"] == event["coarse"]]
    assert len(again) == 1  # the one of the first run, carried in the knowledge base
    table = rows(tmp_path / "resumed" / "signals.csv")
    assert any(float(v) == event["level"] for r in table for k, v in r.items() if k.startswith(PREFIX))


def test_analyze_and_the_sweep_say_what_the_level_changed(formed, capsys):
    """`analyze`'s stages table has a row of the angle error's chatter and overshoot over the episodes
    before the level formed and as many after; a sweep's row has their drops (before over after), the
    median over the axes where a level formed."""
    _, out = formed
    capsys.readouterr()
    assert main(["analyze", str(out), "--no-baselines"]) == 0
    stages = next(s for s in json.loads((out / "analysis.json").read_text())["sections"] if s["id"] == "stages")
    rows = [r for r in stages["table"] if r["stage"] == "3 its level's effect"]
    found = stage3_settling(out)
    assert found and [r["step"] for r in rows] == [s.step for s in found]
    assert all(s.episodes >= 1 and s.chatter_before > 0 and s.overshoot_after > 0 for s in found)
    figures = run_figures(out)
    assert figures["stage3_chatter_drop"] == pytest.approx(float(np.median([s.chatter_drop for s in found])))
    assert figures["stage3_overshoot_drop"] == pytest.approx(float(np.median([s.overshoot_drop for s in found])))


def test_the_level_s_commands_are_counted_apart_from_the_bang_bang_level_s(formed):
    """The bang-bang table's attitude commands are the bang-bang levels' alone; stage 3's level's are
    its own share of the channel's commands (its commands need not be at a bound)."""
    from astrobaby.analysis.attitude import robot_plant
    from astrobaby.analysis.bangbang import attitude_levels, characterise, stage3_levels
    from astrobaby.analysis.runs import load_run
    from astrobaby.analysis.traces import axis_trace

    _, out = formed
    run_ = load_run(out)
    levels, stage3 = attitude_levels(run_.events), stage3_levels(run_.events)
    assert stage3 and not stage3 & levels
    plant = robot_plant(run_)
    shares = []
    for axis in plant.axes:
        trace = axis_trace(run_, plant, axis)
        rows = trace.step >= 0
        apart, together = characterise(trace, levels, rows, stage3), characterise(trace, levels | stage3, rows)
        known = np.isfinite(trace.level)
        ours = known & np.isin(trace.level, list(stage3))
        assert apart.stage3_share == pytest.approx(np.count_nonzero(ours) / np.count_nonzero(known))
        assert apart.commands == together.commands - np.count_nonzero(ours & (np.abs(trace.u) > 1e-9))
        shares.append(apart.stage3_share)
    assert max(shares) > 0
    assert characterise(trace, levels, rows).stage3_share is None  # no stage-3 levels given


def test_a_run_cut_before_the_level_forms_resumes_to_the_same_level(formed, tmp_path):
    """The recent steps the new level starts from are kept in the knowledge base until it forms: a run cut at
    the last episode's end before the event, after the chain stopped growing, gives the same rows resumed."""
    folder, out = formed
    event = events(out, "bang-bang goal passed")[0]
    grown = max(e["step"] for e in events(out, "goal passed"))
    cut = max(int(r["start_step"]) for r in rows(out / "episodes.csv") if grown < int(r["start_step"]) < event["step"])
    path, cut_run = scenario(folder, True), tmp_path / "cut"
    run(path, cut_run, cut)
    assert not events(cut_run, "bang-bang goal passed")
    run(path, cut_run, STEPS - cut, "--resume", str(cut_run))
    for name in ("episodes.csv", "signals.csv"):
        assert (cut_run / name).read_bytes() == (out / name).read_bytes()


def test_the_new_level_starts_from_the_recent_steps_judged_by_its_goal():
    """Its statistics hold, from the step it forms, every recent step that its goal judges (``replay``):
    the robot's trials, without redoing them."""
    from astrobaby.controller import schema_learner
    from astrobaby.controller.experience import replay
    from astrobaby.controller.generalization import Feature
    from astrobaby.controller.levels import Goal, Level

    live = schema_learner("l", {"percept_size": 3, "action_size": 4, "damping": {"form": True}, "seed": 2})
    live.setup(0.0)
    rng = np.random.default_rng(0)
    for k in range(400):  # calibrated, and the recent steps kept (a goal can still be passed)
        live.set({"percept": rng.normal(size=3), "goal": 1.0})
        live.step(0.2 * k, 0.2)
    assert len(live.chain.trials.items) > 300
    goal = Goal((Feature("channel", (1,)),), (0.0,), (0.5,))
    attitude = live.chain.level(7, goal, 0, (1,))
    attitude.commands = np.array([False, True, False, False])
    live.chain.levels.append(attitude)
    fine = live.chain.damp(attitude, 0.95)
    judged = list(replay(Level(0, fine.goal, 0), live.chain.trials))
    count, n, _ = fine.typical.statistics()[()]
    assert count == len(judged) > 300 and np.sum(n, axis=1).tolist() == [len(judged)] * 4


def test_where_neither_level_knows_a_rule_the_random_signal_comes_as_doublets():
    """Within the bang-bang level's band, where neither it nor its stage-3 level knows a rule, each random
    command on its channel is followed by its mirror about mid-range (``damping.doublets``); with the
    switch off, the same random signal is given as it comes; a new episode starts no second half."""
    from astrobaby.controller import schema_learner
    from astrobaby.controller.doublets import Doublets
    from astrobaby.controller.generalization import Feature
    from astrobaby.controller.levels import Goal

    def decisions(doublets: bool, steps: int = 12, restart_at: int | None = None) -> list[float]:
        params = {"percept_size": 3, "action_size": 4, "seed": 2, "attention": {"explored": False}}
        live = schema_learner("l", params | {"damping": {"form": True, "doublets": doublets}})
        live.setup(0.0)
        rng = np.random.default_rng(0)
        for k in range(200):  # calibrated; no recent steps kept, so the stage-3 level starts knowing nothing
            live.set({"percept": rng.normal(size=3), "goal": 1.0})
            live.step(0.2 * k, 0.2)
        attitude = live.chain.level(7, Goal((Feature("channel", (1,)),), (0.0,), (0.5,)), 0, (1,))
        attitude.commands = np.array([False, True, False, False])
        live.chain.levels.append(attitude)
        assert live.chain.damp(attitude, 0.95) is attitude.hold
        percept, context = np.array([50.0, 0.01, 0.0]), np.array([50.0, 0.01, 0.0])  # f at c, not moving
        out = []
        for k in range(steps):
            if k == restart_at:
                live.decision.restart()
            action = live.decision.decide(live.chain.levels, percept, context)
            assert live.decision.explored[1] and live.decision.source[1] == -1  # the random signal's
            out.append(float(action[1]))
        return out

    given = decisions(True)
    assert all(b == -a for a, b in zip(given[0::2], given[1::2])), given  # the grid is symmetric about 0
    raw = decisions(False)
    assert raw[0::2] == given[0::2] and raw[1::2] != given[1::2]  # the first halves are the random signal's
    cut = decisions(True, 4, restart_at=1)  # a doublet's first half, then a new episode
    assert cut[1] == raw[1] and cut[2] == -cut[1]

    grid = [[-1.0, -0.5, 0.0, 0.5, 1.0]]
    d = Doublets(grid)
    d.begin()
    assert d(0, 0.5) == 0.5
    d.begin()  # not continued at this step: forgotten
    d.begin()
    assert d(0, 1.0) == 1.0
    d.begin()
    assert d(0, -0.5) == -1.0
    d.begin()
    assert d(0, -0.5) == -0.5
