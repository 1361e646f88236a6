"""``astrobaby analyze DIR``: every section and figure on a tiny planar run; partial analyses;
bad input (one line, exit 2); the baseline component types."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from policies import with_learner

from astrobaby.analysis.baselines import lqr_baseline, time_optimal_baseline
from astrobaby.analysis.runs import read_events
from astrobaby.cosim.cli import main
from astrobaby.cosim.errors import ParameterError
from astrobaby.cosim.testing import check_slave

ROOT = Path(__file__).resolve().parent.parent
SECTIONS = ["run", "stages", "bangbang", "describing_function", "phase_plane", "baselines"]


@pytest.fixture(scope="session")
def planar_run(tmp_path_factory) -> Path:
    """A short beacon_planar run with the plane's earlier settings (preset plane-v1: the first
    generalization over 600 schemata, the attitude level's swing wide enough for every section):
    the learner passes its first goal at step 1200."""
    tmp = tmp_path_factory.mktemp("planar")
    scenario = tmp / "beacon_planar.yaml"
    scenario.write_text(with_learner((ROOT / "scenarios" / "beacon_planar.yaml").read_text(), "preset: plane-v1"))
    out = tmp / "run"
    assert main(["run", str(scenario), "-o", str(out), "--steps", "2500", "--no-progress"]) == 0
    return out


@pytest.fixture(scope="session")
def analysed(planar_run) -> dict:
    assert main(["analyze", str(planar_run), "--episodes", "3", "--window", "500", "--no-progress"]) == 0
    return json.loads((planar_run / "analysis.json").read_text())


def test_analyze_writes_every_section_and_every_figure(planar_run, analysed):
    assert analysed["run"] == str(planar_run)
    assert [s["id"] for s in analysed["sections"]] == SECTIONS
    for s in analysed["sections"]:
        assert set(s) == {"id", "title", "text", "table", "figures"}
        assert isinstance(s["text"], str) and s["text"]
        assert isinstance(s["table"], (dict, list))
        for f in s["figures"]:
            assert f.startswith("figures/") and (planar_run / f).stat().st_size > 1000, f
    figures = {f for s in analysed["sections"] for f in s["figures"]}
    assert figures == {
        "figures/stages_yaw.png",
        "figures/chatter_yaw.png",
        "figures/describing_function_yaw.png",
        "figures/phase_plane_yaw.png",
        "figures/baselines.png",
    }


def _section(doc, id_):
    return next(s for s in doc["sections"] if s["id"] == id_)


def test_stage_1_is_the_knowledge_bases_first_generalization(planar_run, analysed):
    first = next(e for e in read_events(planar_run / "kb.sqlite") if e["kind"] in ("feature found", "goal passed"))
    rows = _section(analysed, "stages")["table"]
    assert rows[0]["stage"].startswith("1") and rows[0]["step"] == first["step"]


def test_baselines_start_like_the_learner_and_reach_the_beacon(planar_run, analysed):
    """Same seed, same episode starts: the baselines' t_optimal per episode equals the learner's;
    both python-control baselines reach the beacon in every one of the 3 episodes."""
    learner = np.genfromtxt(planar_run / "episodes.csv", delimiter=",", names=True)
    for law in ("time-optimal", "lqr"):
        base = np.genfromtxt(planar_run / "baselines" / law / "episodes.csv", delimiter=",", names=True)
        assert len(base) == 3
        np.testing.assert_allclose(base["t_optimal"], learner["t_optimal"][:3], rtol=1e-12)
        assert base["reached"].all()
    rows = _section(analysed, "baselines")["table"]
    assert [r["controller"] for r in rows][-2:] == ["time-optimal baseline", "lqr baseline"]


def test_a_run_without_learner_or_episodes_gives_a_partial_analysis(tmp_path, capsys):
    out = tmp_path / "slew"
    assert main(["run", str(ROOT / "scenarios" / "open_loop_slew.yaml"), "-o", str(out), "--no-progress"]) == 0
    assert main(["analyze", str(out), "--no-progress"]) == 0
    doc = json.loads((out / "analysis.json").read_text())
    assert [s["id"] for s in doc["sections"]] == SECTIONS
    assert "no learner" in _section(doc, "stages")["text"]
    assert "does not record robot.angles[0]" in _section(doc, "bangbang")["text"]
    assert "no episodes" in _section(doc, "baselines")["text"]


def _error(capsys, argv) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("astrobaby: error: ") and "\n" not in err and "Traceback" not in err
    return err


def test_a_run_made_with_a_relative_scenario_path_is_analysed_from_anywhere(tmp_path, monkeypatch):
    """``astrobaby run scenarios/x.yaml`` then ``cd runs/x && astrobaby analyze .``: the summary names the
    scenario by its absolute path."""
    made, elsewhere = tmp_path / "made", tmp_path / "elsewhere"
    (made / "scenarios").mkdir(parents=True)
    elsewhere.mkdir()
    shutil.copy(ROOT / "scenarios" / "open_loop_slew.yaml", made / "scenarios")
    monkeypatch.chdir(made)
    assert main(["run", "scenarios/open_loop_slew.yaml", "-o", "runs/slew", "--no-progress"]) == 0
    summary = json.loads((made / "runs" / "slew" / "summary.json").read_text())
    assert summary["scenario_file"] == str(made / "scenarios" / "open_loop_slew.yaml")
    monkeypatch.chdir(elsewhere)
    assert main(["analyze", str(made / "runs" / "slew"), "--no-progress"]) == 0


def test_a_folder_that_is_not_a_run_is_one_line_exit_2(tmp_path, capsys):
    assert "not a run (no summary.json)" in _error(capsys, ["analyze", str(tmp_path)])
    assert "no such folder" in _error(capsys, ["analyze", str(tmp_path / "missing")])
    (tmp_path / "summary.json").write_text("{not json")
    assert "not a readable summary" in _error(capsys, ["analyze", str(tmp_path)])
    (tmp_path / "summary.json").write_text(json.dumps({"scenario_file": str(tmp_path / "gone.yaml")}))
    assert "gone.yaml not found" in _error(capsys, ["analyze", str(tmp_path)])


def test_bad_options_and_a_broken_signals_file_are_one_line_exit_2(planar_run, tmp_path, capsys):
    assert "--episodes must be >= 1" in _error(capsys, ["analyze", str(planar_run), "--episodes", "0"])
    assert "--late must be in (0, 1]" in _error(capsys, ["analyze", str(planar_run), "--late", "1.5"])
    broken = tmp_path / "broken"
    shutil.copytree(planar_run, broken, ignore=shutil.ignore_patterns("baselines", "figures"))
    (broken / "signals.csv").write_text("time,robot.distance\n0.0,abc\n")
    before = (broken / "episodes.csv").read_bytes()
    assert "signals.csv: not a numeric table" in _error(capsys, ["analyze", str(broken)])
    assert (broken / "episodes.csv").read_bytes() == before


PARAMS = {"alpha_max": [0.2], "bound": [1.0], "step": 0.2}


@pytest.mark.parametrize("factory", [time_optimal_baseline, lqr_baseline])
def test_baselines_are_slaves(factory):
    check_slave(lambda: factory("b", PARAMS), inputs={"error": np.array([0.4]), "angular_velocity": np.array([0.1])})
    with pytest.raises(ParameterError, match="bound"):
        factory("b", {**PARAMS, "bound": [1.0, 1.0]})
    with pytest.raises(ParameterError):
        factory("b", {**PARAMS, "gain": 3})


@pytest.mark.parametrize("factory", [time_optimal_baseline, lqr_baseline])
def test_baselines_turn_towards_the_beacon_and_thrust_only_when_aligned(factory):
    b = factory("b", PARAMS)
    b.setup(0.0)
    b.set({"error": np.array([1.0]), "angular_velocity": np.array([0.0])})
    b.step(0.0, 0.2)
    torque, main_ = b.get(["torque", "main"])
    assert torque[0] > 0.5 and main_ == 0.0  # a positive command reduces a positive error
    b.set({"error": np.array([0.01]), "angular_velocity": np.array([0.0])})
    b.step(0.2, 0.2)
    assert b.get(["main"])[0] == 1.0


@pytest.fixture(scope="session")
def analysed_3d(quick_3d_run, tmp_path_factory) -> tuple[Path, dict]:
    """The analysis of a copy of ``quick_3d_run`` (conftest.py): at step 3200 the learner finds both
    angles (x1 yaw, x2 pitch) and passes each to a level of its own."""
    out = tmp_path_factory.mktemp("beacon3d") / "run"
    shutil.copytree(quick_3d_run, out)
    assert main(["analyze", str(out), "--no-baselines", "--no-progress"]) == 0
    return out, json.loads((out / "analysis.json").read_text())


def test_analyze_works_in_3d_on_both_attitude_axes(analysed_3d):
    """beacon.yaml (3-D, layout sub, every 5th step recorded): yaw and pitch are analysed each."""
    out, doc = analysed_3d
    assert [r["axis"] for r in _section(doc, "bangbang")["table"]] == ["yaw", "pitch"]
    assert _section(doc, "phase_plane")["figures"] == ["figures/phase_plane_yaw.png", "figures/phase_plane_pitch.png"]
    assert "every 5 steps" in _section(doc, "bangbang")["text"]
    assert "--no-baselines" in _section(doc, "baselines")["text"]


def test_each_axis_stage_1_cites_the_feature_of_its_own_angle(analysed_3d):
    """The yaw row cites the feature found on the yaw angle (percept channel 1, x1), the pitch row the
    one on the pitch angle (channel 2, x2) -- each at the step of its own "feature found" event."""
    out, doc = analysed_3d
    found = {tuple(e["channels"]): e for e in read_events(out / "kb.sqlite") if e["kind"] == "feature found"}
    assert {(1,), (2,)} <= set(found)
    rows = {r["axis"]: r for r in _section(doc, "stages")["table"] if r["stage"].startswith("1")}
    for axis, channel in (("yaw", 1), ("pitch", 2)):
        e = found[(channel,)]
        assert rows[axis]["criterion"].endswith(f": {e['feature']} = {e['c']:.4g}"), axis
        assert rows[axis]["step"] == e["step"]
    for axis, channel in (("yaw", 1), ("pitch", 2)):
        e = found[(channel,)]
        assert rows[axis]["criterion"] == f"first feature found on its angle: {e['feature']} = {e['c']:.4g}"


@pytest.mark.parametrize(
    "connection, permutation, channels",
    [
        ("learner.percept <- robot.sensors", None, {"yaw": 1, "pitch": 2}),
        ("learner.percept <- robot.sensors", [2, 0, 1], {"yaw": 2, "pitch": 0}),  # percept[j] = sensors[perm[j]]
        ("learner.percept <- robot.angles", None, {"yaw": 0, "pitch": 1}),
        ("learner.percept[0] <- robot.sensors[2]", None, {"yaw": None, "pitch": 0}),
    ],
)
def test_the_percept_channel_of_each_angle(connection, permutation, channels):
    from astrobaby.analysis.analyze import _angle_channel
    from astrobaby.analysis.attitude import robot_plant
    from astrobaby.analysis.runs import Run
    from astrobaby.cosim.scenario import scenario_from_text

    text = (
        (ROOT / "scenarios" / "beacon.yaml")
        .read_text()
        .replace("  - learner.percept <- robot.sensors\n", f"  - {connection}\n")
    )
    summary = {"channel_permutation": {"learner.percept": {"perm": permutation}}} if permutation else {}
    run = Run(ROOT, summary, scenario_from_text(text), None, None, None)
    plant = robot_plant(run)
    assert {a.name: _angle_channel(run, plant, "learner", a) for a in plant.axes} == channels


def test_the_same_run_gives_the_same_analysis(planar_run, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(planar_run, copy, ignore=shutil.ignore_patterns("baselines", "figures", "analysis.json"))
    texts = []
    for _ in range(2):
        assert main(["analyze", str(copy), "--no-baselines", "--no-progress"]) == 0
        texts.append((copy / "analysis.json").read_text())
    assert texts[0] == texts[1]


def test_baselines_of_more_episodes_than_the_learner_finished_compare_the_common_ones(tmp_path):
    """A short run: the learner finished 2 episodes, each baseline ran 3; the table and the figure
    compare the first 2 (this raised an IndexError in the figure)."""
    from astrobaby.analysis.sections import baselines_section

    def episodes(steps, reached):
        return {
            "steps": np.array(steps, float),
            "reached": np.array(reached, float),
            "t_optimal": np.array([50.0] * len(steps)),
        }

    learner = episodes([400, 120], [0, 1])
    baselines = {law: {"episodes": episodes([90, 80, 70], [1, 1, 1])} for law in ("time-optimal", "lqr")}
    (tmp_path / "figures").mkdir()
    doc = baselines_section(learner, baselines, 1, tmp_path / "figures", None)
    same = [r for r in doc["table"] if r["controller"] == "learner, the same episodes"][0]
    assert same["episodes"] == 2 and same["reached"] == 1
    assert all(r["episodes"] == 2 for r in doc["table"] if r["controller"].endswith("baseline"))
    assert "first 2 episodes" in doc["text"]
    assert (tmp_path / "figures" / "baselines.png").stat().st_size > 0


def test_the_random_signals_share_is_that_of_the_rows_whose_channel_had_no_rule():
    from astrobaby.analysis.attitude import Axis
    from astrobaby.analysis.bangbang import characterise
    from astrobaby.analysis.traces import Trace

    axis = Axis("yaw", angle=0, body_axis=2, channel=3, bound=1.0, alpha_max=0.2)
    n = 8
    u = np.array([1.0, -1.0, 0.3, 0.0, 1.0, -1.0, 1.0, 0.0])
    level = np.array([-1, 2, -1, -1, 2, 2, 3, 2], dtype=float)  # -1: the bootstrap's random signal
    trace = Trace(
        axis, np.arange(n) * 0.2, np.arange(n), np.zeros(n), np.zeros(n), u, level, np.zeros(n, int), 0.2, True
    )
    late = np.arange(n) >= 2
    stats = characterise(trace, {2, 3}, late)
    assert stats.random_share == pytest.approx(2 / 6)  # rows 2 and 3 of rows 2-7, a zero command counted too
    assert stats.saturated == pytest.approx(1.0)  # the attitude levels' non-zero commands: rows 4-6, all at the bound
    without = Trace(axis, trace.time, trace.step, trace.e, trace.rate, u, np.full(n, np.nan), trace.episode, 0.2, True)
    assert characterise(without, set(), late).random_share is None  # no learner: nothing to attribute
