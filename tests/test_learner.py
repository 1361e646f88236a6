"""The schema learner as a component: the Slave contract, its knowledge base, honesty
(channels permuted), determinism, and the paper's first stage on scenarios/beacon.yaml."""

import csv
import fcntl
import json
import re
import sqlite3
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from policies import random_policy, with_defaults, with_learner

from astrobaby.controller import schema_learner
from astrobaby.cosim.cli import main
from astrobaby.cosim.testing import check_slave

ROOT = Path(__file__).resolve().parent.parent
BEACON = ROOT / "scenarios" / "beacon.yaml"
ANGLE_CHANNELS = {1, 2}  # plant sensor channels: [distance, yaw, pitch]


def test_the_learner_is_a_slave():
    params = {"percept_size": 3, "action_size": 2, "perception": {"calibration_steps": 3}}
    check_slave(
        lambda: schema_learner("l", params), inputs={"percept": np.array([1.0, 2.0, 3.0]), "goal": 1.0}, steps=8
    )


def test_its_commands_take_the_levels_of_its_action_set():
    learner = schema_learner(
        "l",
        {
            "percept_size": 2,
            "action_size": 3,
            "perception": {"calibration_steps": 2},
            "action": {"low": [-1, 0, -2], "high": [1, 1, 2], "levels": 5},
        },
    )
    learner.setup(0.0)
    seen = set()
    for k in range(50):
        learner.set({"percept": np.array([np.sin(k), np.cos(k)]), "goal": float(k % 7)})
        learner.step(k * 0.1, 0.1)
        a = learner.get(["action"])[0]
        seen |= {tuple(a)}
        assert {a[0]} <= {-1, -0.5, 0, 0.5, 1} and {a[2]} <= {-2, -1, 0, 1, 2} and 0 <= a[1] <= 1
    assert len(seen) > 10  # the bootstrap: random signals to the actuators
    learner.terminate()


def test_nothing_in_controller_names_what_a_channel_means():
    words = re.compile(r"\b(angles?|euler|nose|beacon|distance|thrust|yaw|pitch|roll|torque|velocity)\b", re.I)
    hits = [
        f"{p.name}:{i}: {line.strip()}"
        for p in (ROOT / "controller").glob("*.py")
        for i, line in enumerate(p.read_text().splitlines(), 1)
        if words.search(line)
    ]
    assert hits == []


def run(tmp_path, name, *extra, scenario=BEACON):
    out = tmp_path / name
    assert main(["run", str(scenario), "-o", str(out), "--no-progress", *extra]) == 0
    return out, json.loads((out / "summary.json").read_text())


def first_finding(summary):
    events = summary["components"]["learner"]["events"]
    return next(e for e in events if e["kind"] == "feature found")


def first_findings(summary):
    """The features of the first generalization (one event per feature, all at its step)."""
    events = [e for e in summary["components"]["learner"]["events"] if e["kind"] == "feature found"]
    return [e for e in events if e["step"] == events[0]["step"]]


def assert_stage_1(summary, perm=(0, 1, 2)):
    """Sec. III: "the Euler angle between the nose of the sub and the goal are very small in all the
    good schemata, so it creates ... make sensor_n = 0"; the first stage nulls "the Euler angles".
    ``perm[j]``: the plant channel the learner's channel j is."""
    found = first_findings(summary)
    assert {perm[c] for f in found for c in f["channels"]} == ANGLE_CHANNELS, found
    assert all(abs(f["c"]) < 0.3 for f in found), found  # rad: small against the channels' +-pi range
    kinds = [e["kind"] for e in summary["components"]["learner"]["events"]]
    assert {"level created", "goal passed"} <= set(kinds)


@pytest.mark.parametrize("seed", [1, 2])
def test_stage_1_with_channels_permuted_finds_the_permuted_angle_channels(tmp_path, seed):
    text = with_defaults(BEACON.read_text(), "generalization")  # the first generalization within 7500 steps
    text = text.replace("seed: 1\n", "seed: 1\nchannel_permutation: 5\n", 1)
    scenario = tmp_path / "permuted.yaml"
    scenario.write_text(text)
    _, summary = run(tmp_path, f"p{seed}", "--steps", "7500", "--seed", str(seed), scenario=scenario)
    perm = summary["channel_permutation"]["learner.percept"]["perm"]
    assert perm != [0, 1, 2]  # really permuted
    assert_stage_1(summary, perm)  # learner channel j = plant perm[j]


def test_stage_1_aims_where_the_schemata_goodness_peaks_not_at_the_good_schemata_mean(tmp_path):
    """beacon.yaml, seed 5 (a development seed): the good schemata's mean holds the nose 0.085 rad off the
    beacon on one angle (0.15 rad before the changes' quanta left out their jumps, 2026-12-25); the vertex
    of the goodness curve over every schema (``generalization.peak_window``, the default) finds the same
    features within 0.06 rad of it."""
    mean = tmp_path / "mean.yaml"
    mean.write_text(BEACON.read_text().replace("{min_schemata: 6000}", "{min_schemata: 6000, peak_window: null}"))
    assert "peak_window: null" in mean.read_text()
    _, by_mean = run(tmp_path, "mean", "--steps", "10200", "--seed", "5", scenario=mean)
    _, by_peak = run(tmp_path, "peak", "--steps", "10200", "--seed", "5")
    before, after = first_findings(by_mean), first_findings(by_peak)
    assert [(f["feature"], f["step"]) for f in before] == [(f["feature"], f["step"]) for f in after]
    assert max(abs(f["c"]) for f in before) > 0.08, before
    assert max(abs(f["c"]) for f in after) < 0.06, after
    assert [f["good_mean"] for f in after] == [f["c"] for f in before]  # the mean it moved from, in the event
    assert_stage_1(by_peak)


def test_the_same_seed_gives_the_same_episodes(tmp_path):
    a, _ = run(tmp_path, "a", "--steps", "1500")
    b, _ = run(tmp_path, "b", "--steps", "1500")
    assert (a / "episodes.csv").read_text() == (b / "episodes.csv").read_text()
    assert (a / "signals.csv").read_text() == (b / "signals.csv").read_text()


def test_episodes_csv_has_the_paper_columns(tmp_path):
    out, _ = run(tmp_path, "e", "--steps", "900")
    with open(out / "episodes.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert {
        "episode",
        "start_distance",
        "steps",
        "reached",
        "distance_per_step",
        "t_optimal",
        "n_schemata",
        "n_killed",
    } <= set(rows[0])
    for r in rows:
        assert float(r["distance_per_step"]) == pytest.approx(float(r["start_distance"]) / int(r["steps"]))
        assert 0 < float(r["t_optimal"]) < int(r["steps"]) or r["reached"] == "1"


def test_the_knowledge_base_holds_the_network_and_a_run_resumes_from_it(tmp_path, capsys):
    quick = tmp_path / "quick.yaml"  # the first generalization over 600 schemata, not 6000
    quick.write_text(
        with_learner(with_defaults(BEACON.read_text(), "generalization"), "generalization: {min_schemata: 600}")
    )
    first, _ = run(tmp_path, "first", "--steps", "2000", scenario=quick)
    db = sqlite3.connect(first / "kb.sqlite")
    assert db.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    levels = db.execute("SELECT COUNT(*) FROM levels").fetchone()[0]
    schemata = db.execute("SELECT COUNT(*) FROM schemata").fetchone()[0]
    kinds = {k for (k,) in db.execute("SELECT kind FROM events")}
    links = db.execute("SELECT COUNT(*) FROM goal_links").fetchone()[0]
    db.close()
    assert levels >= 2 and schemata > 100 and links == levels - 1 and "goal passed" in kinds
    second, summary = run(tmp_path, "second", "--steps", "300", "--resume", str(first), scenario=quick)
    db = sqlite3.connect(second / "kb.sqlite")
    step = json.loads(dict(db.execute("SELECT key, value FROM meta"))["step"])
    assert step == 2000 + 300 and db.execute("SELECT COUNT(*) FROM levels").fetchone()[0] >= levels
    db.close()
    assert summary["resumed_from"] == str(first)
    assert main(["kb", "show", str(second / "kb.sqlite"), "--dot", str(tmp_path / "kb.dot")]) == 0
    out = capsys.readouterr().out
    assert "levels (coarsest first):" in out and "goal passed" in out
    assert "experience statistics in " in out and " situation cells" in out
    assert (tmp_path / "kb.dot").read_text().startswith("digraph knowledge {")
    # piped into a reader that stops early (`| head -1`): no traceback, exit 0.  The pipe is made one
    # page small (the child is still importing), so that the listing cannot fit in it
    shown = subprocess.Popen(
        [sys.executable, "-m", "astrobaby", "kb", "show", str(second / "kb.sqlite"), "--top", "500"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        cwd=ROOT,
    )
    fcntl.fcntl(shown.stdout.fileno(), fcntl.F_SETPIPE_SZ, 4096)
    assert shown.stdout.readline().startswith(b"knowledge base ")
    shown.stdout.close()
    assert shown.wait(timeout=60) == 0
    assert b"Traceback" not in shown.stderr.read()


def test_a_knowledge_base_that_is_not_ours_is_one_line(tmp_path, capsys):
    bad = tmp_path / "old"
    bad.mkdir()
    (bad / "kb.sqlite").write_text("not a database")
    assert (
        main(["run", str(BEACON), "-o", str(tmp_path / "x"), "--steps", "10", "--resume", str(bad), "--no-progress"])
        == 2
    )
    err = capsys.readouterr().err
    assert f"--resume {bad}: {bad / 'kb.sqlite'} is not an astrobaby knowledge base (" in err
    assert err.count("\n") == 1 and not (tmp_path / "x" / "kb.sqlite").exists()
    assert main(["kb", "show", str(bad / "kb.sqlite")]) == 2


@pytest.mark.parametrize("what, message", [("empty", "no kb.sqlite there"), ("missing", "no such folder")])
def test_resuming_from_a_folder_with_no_knowledge_is_one_line(tmp_path, capsys, what, message):
    earlier = tmp_path / what
    if what == "empty":
        earlier.mkdir()
    assert (
        main(
            ["run", str(BEACON), "-o", str(tmp_path / "x"), "--steps", "10", "--resume", str(earlier), "--no-progress"]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert err == f"astrobaby: error: --resume {earlier}: {message}\n"


def test_resuming_a_scenario_with_nothing_to_resume_is_one_line(tmp_path, capsys):
    assert (
        main(
            [
                "run",
                str(ROOT / "scenarios" / "open_loop_slew.yaml"),
                "-o",
                str(tmp_path / "x"),
                "--steps",
                "5",
                "--resume",
                str(tmp_path),
                "--no-progress",
            ]
        )
        == 2
    )
    assert capsys.readouterr().err == (
        f"astrobaby: error: --resume {tmp_path}: no component of open_loop_slew continues from an earlier run\n"
    )


def test_a_run_resumed_into_its_own_folder_continues_its_knowledge_in_place(tmp_path):
    def network(folder):
        db = sqlite3.connect(folder / "kb.sqlite")
        try:
            step = json.loads(dict(db.execute("SELECT key, value FROM meta"))["step"])
            return step, db.execute("SELECT COUNT(*) FROM schemata").fetchone()[0]
        finally:
            db.close()

    first, _ = run(tmp_path, "x", "--steps", "600")
    step, schemata = network(first)
    assert step == 600 and schemata > 0
    again, summary = run(tmp_path, "x", "--steps", "200", "--resume", str(first))
    assert again == first and summary["resumed_from"] == str(first)
    step_after, schemata_after = network(first)
    assert step_after == 600 + 200 and schemata_after >= schemata


def test_a_learner_resumes_only_into_a_folder_of_its_own(tmp_path):
    from astrobaby.cosim.errors import ParameterError

    (tmp_path / "kb.sqlite").write_bytes(b"")
    with pytest.raises(ParameterError, match="no run_dir cannot continue from") as info:
        schema_learner("l", {"percept_size": 1, "action_size": 1, "resume": str(tmp_path)})
    assert info.value.path == ("resume",)


def test_the_master_names_no_file_of_a_component():
    """cosim passes ``run_dir`` and ``resume``; the learner takes its knowledge base itself."""
    hits = [
        f"{p.name}:{i}"
        for p in (ROOT / "cosim").rglob("*.py")
        for i, line in enumerate(p.read_text().splitlines(), 1)
        if "kb.sqlite" in line
    ]
    assert hits == []


DI = """\
name: di
seed: {seed}
step: 0.2
stop: {{steps: 10000}}
order: [learner, plant]
components:
  plant: {{type: test-double-integrator}}
  learner:
    type: schema-learner
    parameters: {{percept_size: 1, action_size: 1,
                 perception: {{calibration_steps: {calibration}}}}}
connections:
  - learner.percept <- plant.y
  - learner.goal <- plant.y[0]
  - plant.u <- learner.action
record: [plant.x]
episodes:
  component: plant
  notify: [learner]
  reset: {{x0: {{low: -3, high: 3}}}}
  max_steps: 200
"""


def mean_error_by_fifth(tmp_path, seed, calibration, judged_ahead=None):
    path = tmp_path / f"di{seed}-{calibration}.yaml"
    path.write_text(DI.format(seed=seed, calibration=calibration))
    out, summary = run(tmp_path, path.stem, scenario=path)
    if judged_ahead is not None:
        judged_ahead.append(goal_judged_ahead(summary))
    with open(out / "signals.csv", newline="") as f:
        x = np.abs([float(r["plant.x"]) for r in csv.DictReader(f)])
    return [float(x[i * len(x) // 5 : (i + 1) * len(x) // 5].mean()) for i in range(5)]


def goal_judged_ahead(summary) -> list[int]:
    """The steps at which the learner chose to judge the creator's goal ahead (at most one)."""
    return [e["step"] for e in summary["components"]["learner"]["events"] if e["kind"] == "goal judged ahead"]


def test_on_a_plant_it_never_saw_it_learns_to_null_its_goal(tmp_path):
    """A 1-D double integrator (x'' = 0.2 u), goal |x|: after learning, the error over the last
    fifth of the run is under a third of a random policy's (the bootstrap alone: calibration
    never ends), for three seeds; and it shrinks from the first fifth.  Its learner block gives
    the sizes only: the learner judges its goal ahead because it sees x pass 0 in its first
    episodes (steps 83 / 189 / 234; docs/notebook.md, 2026-12-22)."""
    random = mean_error_by_fifth(tmp_path, 1, 10**9)
    for seed in (1, 2, 3):
        ahead = []
        learned = mean_error_by_fifth(tmp_path, seed, 100, ahead)
        assert len(ahead[0]) == 1 and ahead[0][0] < 1000, (seed, ahead)  # in the first episodes
        assert learned[-1] < np.mean(random) / 3, (seed, learned, random)
        assert learned[-1] < learned[0], (seed, learned)


PLANAR = ROOT / "scenarios" / "beacon_planar.yaml"


def reach_rate(out: Path) -> float:
    """The share of the episodes over the last two thirds that reached the beacon."""
    with open(out / "episodes.csv", newline="") as f:
        reached = [int(r["reached"]) for r in csv.DictReader(f)]
    return float(np.mean(reached[len(reached) // 3 :]))


def assert_reaches_the_beacon(learned: Path, random: Path) -> None:
    """The acceptance of issue 6 on a robot plant: the beacon reached in at least half of the last
    episodes -- and at least three times as often as a random policy (the bootstrap alone)."""
    rates = reach_rate(learned), reach_rate(random)
    assert rates[0] >= max(0.5, 3 * rates[1]), rates


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_in_the_plane_learning_reaches_the_beacon_in_most_episodes(tmp_path, seed):
    """The paper's protocol in the plane (30 000 steps): over the last two thirds of the episodes the
    learner reaches the beacon in at least half of them, three times as often as a random policy
    (measured 0.93 / 0.64 / 0.67 for seeds 1-3, random 0.04-0.08)."""
    learned, summary = run(tmp_path, "learned", "--seed", str(seed), scenario=PLANAR)
    assert goal_judged_ahead(summary) == []  # a distance to 0 never passes its target: judged as it is
    random_text = random_policy(PLANAR.read_text())
    random_scenario = tmp_path / "random.yaml"
    random_scenario.write_text(random_text)
    random, _ = run(tmp_path, "random", "--seed", str(seed), scenario=random_scenario)
    assert_reaches_the_beacon(learned, random)


def last_fifth_distance_per_step(out: Path) -> float:
    """The paper's learning-curve value, mean over the last 20 % of the episodes."""
    with open(out / "episodes.csv", newline="") as f:
        dps = [float(r["distance_per_step"]) for r in csv.DictReader(f)]
    return float(np.mean(dps[-max(1, len(dps) // 5) :]))


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_in_3d_the_learning_curve_rises_to_three_times_a_random_policy(tmp_path, seed):
    """Issue 4's acceptance on scenarios/beacon.yaml (the 3-D robot, 40 000 steps): the mean
    ``distance_per_step`` over the last 20 % of the episodes is at least three times a random
    policy's (the bootstrap alone); measured 0.110 / 0.098 / 0.128 against 0.031 / 0.027 / 0.026.
    On the way: stage 1 nulls both angles, and each angle's level commands the couple that turns it
    (the yaw couple the yaw, the pitch couple the pitch), the first level the main engine.  Stage 2's
    refinement: the oscillation amplitude of the angle errors (mean over yaw and pitch) over the last
    10 episodes is under that of the first 10 after the goal was passed (measured 0.26 -> 0.07,
    0.74 -> 0.06, 0.09 -> 0.04 rad)."""
    learned, summary = run(tmp_path, "learned", "--seed", str(seed))
    assert_stage_1(summary)
    levels = summary["components"]["learner"]["levels"]
    commands = {lv["goal"].split(" = ")[0]: lv["commands"] for lv in levels}
    assert commands["make x1"] == [3] and commands["make x2"] == [2], commands
    ids = {lv["goal"].split(" = ")[0]: lv["id"] for lv in levels}
    with open(learned / "signals.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    late = rows[2 * len(rows) // 3 :]
    for channel, goal in ((3, "make x1"), (2, "make x2")):  # its own level's rule, or the random signal
        source = {float(r[f"learner.command_levels[{channel}]"]) for r in late}
        assert source == {-1.0, float(ids[goal])}, (channel, source)
    random_scenario = tmp_path / "random.yaml"
    random_scenario.write_text(random_policy(BEACON.read_text()))
    random, _ = run(tmp_path, "random", "--seed", str(seed), scenario=random_scenario)
    rates = last_fifth_distance_per_step(learned), last_fifth_distance_per_step(random)
    assert rates[0] >= 3 * rates[1], rates
    first, last = stage_2_amplitudes(learned)
    assert np.mean(last) < np.mean(first), (first, last)


def stage_2_amplitudes(out: Path) -> tuple[list[float], list[float]]:
    """The refinement of stage 2: per attitude axis, the angle-error oscillation amplitude (median
    half-cycle peak, ``astrobaby analyze``'s characterisation) over the first 10 episodes that start
    after the goal was passed, and over the last 10 episodes."""
    from astrobaby.analysis.attitude import robot_plant
    from astrobaby.analysis.bangbang import attitude_levels, characterise
    from astrobaby.analysis.runs import load_run
    from astrobaby.analysis.traces import axis_trace

    run_ = load_run(out)
    plant = robot_plant(run_)
    levels = attitude_levels(run_.events)
    passed = min(e["step"] for e in run_.events if e["kind"] == "goal passed")
    with open(out / "episodes.csv", newline="") as f:
        starts = [(int(r["episode"]), int(r["start_step"])) for r in csv.DictReader(f)]
    after = next(k for k, step in starts if step >= passed)
    first, last = [], []
    for axis in plant.axes:
        trace = axis_trace(run_, plant, axis)
        final = int(trace.episode.max())
        first.append(characterise(trace, levels, (trace.episode >= after) & (trace.episode < after + 10)).amplitude)
        last.append(characterise(trace, levels, trace.episode > final - 10).amplitude)
    return first, last


BEACON_3D = ROOT / "scenarios" / "beacon_3d.yaml"


def plant_channel_by_fifth(out: Path, column: str) -> list[float]:
    with open(out / "signals.csv", newline="") as f:
        x = np.abs([float(r[column]) for r in csv.DictReader(f)])
    return [float(x[i * len(x) // 5 : (i + 1) * len(x) // 5].mean()) for i in range(5)]


def test_in_3d_the_attitude_level_learns_to_null_the_angle_it_was_given(tmp_path):
    """scenarios/beacon_3d.yaml, seed 1: after stage 1 ("make x1 = c", x1 the beacon's yaw), the
    finer level's |yaw| over the last fifth of 12 000 steps is under 0.6 of a random policy's (the
    bootstrap alone; measured 1.14 vs 2.50 rad; seeds 2 and 3 measured 0.52 and 0.36 of it).  The beacon is not reached more often than at
    random: the second angle is not nulled (docs/notebook.md)."""
    learned, summary = run(tmp_path, "learned", "--steps", "12000", scenario=BEACON_3D)
    assert set(first_finding(summary)["channels"]) == {1}
    random_scenario = tmp_path / "random.yaml"
    random_scenario.write_text(random_policy(BEACON_3D.read_text()))
    random, _ = run(tmp_path, "random", "--steps", "12000", scenario=random_scenario)
    yaw, yaw_random = (plant_channel_by_fifth(o, "robot.angles[0]") for o in (learned, random))
    assert yaw[-1] < 0.6 * np.mean(yaw_random), (yaw, yaw_random)


def test_case_3_bayes_pruning_keeps_the_number_of_schemata_bounded(tmp_path):
    """The paper's case 3 in 3-D ("1000 random moves ... a Bayes estimator ... the number of schemata
    remains constant"), scenarios/paper_3d_case3.yaml, seed 1: over the last quarter of 24 000 steps
    the count grows < 5 % (the sweep's ``schema_growth_last_quarter``) while schemata are killed (the
    first kill at step 8 269, 2026-12-25; over 20 000 steps it grows 5.05 %, over 28 000 3.1 %)."""
    from astrobaby.sweep.tables import growth_last_quarter

    out, _ = run(tmp_path, "case3", "--steps", "24000", scenario=ROOT / "scenarios" / "paper_3d_case3.yaml")
    with open(out / "episodes.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    ends = np.array([int(r["start_step"]) + int(r["steps"]) for r in rows])
    n, killed = (np.array([float(r[k]) for r in rows]) for k in ("n_schemata", "n_killed"))
    assert n[-1] > 100
    assert growth_last_quarter(ends, n) < 0.05, (n[ends <= 0.75 * ends[-1]][-1], n[-1])
    assert killed[-1] > killed[ends <= 0.75 * ends[-1]][-1] > 0  # killing goes on while the count stays
