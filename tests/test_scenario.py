"""Scenario validation: every bad input gives one line naming file, line and field."""

import json
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from astrobaby.cosim.cli import main
from astrobaby.cosim.errors import ScenarioError
from astrobaby.cosim.scenario import component_seed, load_scenario

ROOT = Path(__file__).resolve().parents[1]

GOOD = """\
name: t
seed: 3
step: 0.1
stop: {time: 1.0}
components:
  src:
    type: schedule
    parameters:
      time: [0]
      signals: {a: [[1.0, 2.0]], b: [1.0]}
  integ:
    type: test-integrator
    parameters: {size: 2}
connections:
  - integ.u <- src.a
record: [integ.x, src.b]
"""


def write(tmp_path, text, name="s.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def test_a_good_scenario_builds(tmp_path):
    built = load_scenario(write(tmp_path, GOOD)).build()
    assert built.steps == 10
    assert [str(r) for r in built.record] == ["integ.x", "src.b"]
    assert built.algorithm.order == ["src", "integ"]


# (replace this, with that) -> (line, field, message part)
BAD = {
    "unknown component type": (
        ("type: test-integrator", "type: test-integrater"),
        12,
        "components.integ.type",
        "unknown component type 'test-integrater'",
    ),
    "missing field": (("step: 0.1\n", ""), 1, "step", "missing required field"),
    "misspelt field": (("stop: {time: 1.0}", "stpo: {time: 1.0}"), 4, "stpo", "did you mean 'stop'"),
    "misspelt parameter": (
        ("parameters: {size: 2}", "parameters: {sise: 2}"),
        13,
        "components.integ.parameters.sise",
        "unknown field",
    ),
    "wrong type": (
        ("parameters: {size: 2}", "parameters: {size: two}"),
        13,
        "components.integ.parameters.size",
        "integer",
    ),
    "wrong type at top level": (("seed: 3", "seed: [3]"), 2, "seed", "integer"),
    "missing variable": (("integ.u <- src.a", "integ.u <- src.c"), 15, "connections[0]", "src has no variable 'c'"),
    "shape mismatch": (("integ.u <- src.a", "integ.u <- src.b"), 15, "connections[0]", r"shapes (2,) and () differ"),
    "record of a missing variable": (
        ("record: [integ.x, src.b]", "record: [integ.x, src.q]"),
        16,
        "record[1]",
        "src has no variable 'q'",
    ),
    "non-positive step": (("step: 0.1", "step: 0"), 3, "step", "greater than 0"),
    "negative step": (("step: 0.1", "step: -0.1"), 3, "step", "greater than 0"),
    "stop not a whole number of steps": (
        ("stop: {time: 1.0}", "stop: {time: 1.05}"),
        4,
        "stop.time",
        "not a whole number of steps",
    ),
    "yaml syntax": (("  - integ.u <- src.a", "  - [integ.u <- src.a"), 16, "", "YAML syntax error"),
    "duplicate key": (("seed: 3\n", "seed: 3\nstep: 0.2\n"), 4, "step", "duplicate key (first on line 3)"),
    "duplicate parameter": (
        ("      time: [0]\n", "      time: [0]\n      time: [1]\n"),
        10,
        "components.src.parameters.time",
        "duplicate key (first on line 9)",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_is_one_line_with_file_line_and_field_and_exit_code_2(tmp_path, capsys, case):
    (old, new), line, field, message = BAD[case]
    assert old in GOOD
    path = write(tmp_path, GOOD.replace(old, new))
    code = main(["validate", str(path)])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"{path}:{line}: {field + ': ' if field else ''}" in err
    assert message in err


def test_a_top_level_typo_is_answered_with_top_level_fields(tmp_path):
    """`stpe:` -- `step` is among the suggestions, `type` (a component's field) is not."""
    path = write(tmp_path, GOOD.replace("step: 0.1", "stpe: 0.1"))
    with pytest.raises(
        ScenarioError, match=r":3: stpe: unknown field \(did you mean '(stop' or 'step|step' or 'stop)'\?\)$"
    ):
        load_scenario(path)
    path = write(tmp_path, GOOD.replace("type: test-integrator", "tpye: test-integrator"))
    with pytest.raises(ScenarioError, match=r":12: components.integ.tpye: unknown field \(did you mean 'type'\?\)$"):
        load_scenario(path)


def test_a_wrong_value_names_what_it_got_once(tmp_path):
    path = write(tmp_path, GOOD.replace("seed: 3", "seed: 5.5"))
    with pytest.raises(ScenarioError) as exc:
        load_scenario(path)
    assert str(exc.value).endswith(":2: seed: Input should be a valid integer, got 5.5")
    assert str(exc.value).count("got") == 1


def test_the_scenario_file_itself_missing(tmp_path, capsys):
    assert main(["validate", str(tmp_path / "nope.yaml")]) == 2
    assert "nope.yaml: cannot read" in capsys.readouterr().err


def test_debug_shows_the_traceback(tmp_path):
    path = write(tmp_path, GOOD.replace("step: 0.1", "step: 0"))
    with pytest.raises(ScenarioError):
        main(["--debug", "validate", str(path)])


def test_console_script_exit_code_and_no_traceback(tmp_path):
    text = "name: t\nstep: 1\nstop: {steps: 1}\ncomponents:\n  a: {type: nothing}\n"
    path = write(tmp_path, text)
    proc = subprocess.run([sys.executable, "-m", "astrobaby", "validate", str(path)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip() == (
        f"astrobaby: error: {path}:5: components.a.type: unknown component type "
        f"'nothing' (known: {proc.stderr.split('(known: ')[1].strip()}"
    )
    assert "Traceback" not in proc.stderr


def test_seeds_are_derived_per_component_and_reproducible():
    assert component_seed(1, "robot") == component_seed(1, "robot")
    assert component_seed(1, "robot") != component_seed(2, "robot")
    assert component_seed(1, "robot") != component_seed(1, "learner")


def test_run_writes_signals_and_summary(tmp_path):
    path = write(tmp_path, GOOD)
    out = tmp_path / "out"
    assert main(["run", str(path), "-o", str(out), "--no-progress"]) == 0
    lines = (out / "signals.csv").read_text().splitlines()
    assert lines[0] == "time,integ.x[0],integ.x[1],src.b"
    assert len(lines) == 1 + 11
    last = [float(x) for x in lines[-1].split(",")]
    assert last[:3] == pytest.approx([1.0, 1.0, 2.0])
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "ok" and summary["steps"] == 10 and summary["seed"] == 3
    assert "exudyn" in summary["versions"] and summary["wall_time_s"] > 0


def test_steps_and_seed_override(tmp_path):
    path = write(tmp_path, GOOD)
    out = tmp_path / "out"
    assert main(["run", str(path), "-o", str(out), "--no-progress", "--steps", "3", "--seed", "9"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["steps"] == 3 and summary["seed"] == 9
    assert len((out / "signals.csv").read_text().splitlines()) == 1 + 4


def test_a_nan_mid_run_exits_2_and_keeps_what_was_written(tmp_path, capsys):
    text = GOOD.replace("parameters: {size: 2}", "parameters: {size: 2, nan_at: 0.5}")
    path = write(tmp_path, text)
    out = tmp_path / "out"
    assert main(["run", str(path), "-o", str(out), "--no-progress", "--steps", "20"]) == 2
    err = capsys.readouterr().err
    assert "integ.x is not finite at t=0.5" in err and err.count("\n") == 1
    rows = (out / "signals.csv").read_text().splitlines()
    assert len(rows) == 1 + 5  # t = 0 .. 0.4 kept
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "error" and summary["steps"] == 4


EPISODES = (
    GOOD
    + """\
episodes:
  component: integ
  reset: {x0: {low: 0.0, high: 0.5}}
  reach:
    signal: integ.x[0]
    radius: -100
  max_steps: 3
  count: 2
"""
)


def test_episodes_reset_the_component_and_end_the_run(tmp_path):
    text = EPISODES.replace("radius: -100", "radius: 100")  # always reached: episodes of 0 steps
    load_scenario(write(tmp_path, text))  # radius > 0 is valid
    path = write(tmp_path, EPISODES.replace("radius: -100", "radius: 1e-9"))
    out = tmp_path / "out"
    assert main(["run", str(path), "-o", str(out), "--no-progress"]) == 0
    rows = (out / "episodes.csv").read_text().splitlines()
    assert rows[0].startswith("episode,start_step,steps,reached,start_distance")
    assert [r.split(",")[:4] for r in rows[1:]] == [["0", "0", "3", "0"], ["1", "3", "3", "0"]]
    starts = [float(r.split(",")[4]) for r in rows[1:]]  # x[0] right after the reset = drawn x0
    ends = [float(r.split(",")[5]) for r in rows[1:]]
    assert all(0.0 <= s <= 0.5 for s in starts) and starts[0] != starts[1]
    assert ends == pytest.approx([s + 3 * 0.1 for s in starts])
    summary = json.loads((out / "summary.json").read_text())
    assert summary["steps"] == 6 and summary["episodes"] == 2


def test_a_run_ended_by_its_episode_count_shows_a_complete_progress_bar(tmp_path, capsys):
    path = write(tmp_path, EPISODES.replace("radius: -100", "radius: 1e-9"))
    assert main(["run", str(path), "-o", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err
    assert "6/6" in err and "episode count reached" in err and "6/10" not in err.splitlines()[-1]


def test_a_reach_on_a_setpoint_error_must_hold(tmp_path):
    """reach.target: the value is |signal - target|; reach.hold: on that many consecutive steps.
    x = x0 + 0.1 n passes through 0.2 +- 0.15 from x0 = 0: inside at n = 1..3, reached on the 3rd."""
    text = (
        EPISODES.replace("reset: {x0: {low: 0.0, high: 0.5}}", "reset: {x0: 0.0}")
        .replace("radius: -100", "radius: 0.15\n    target: 0.2\n    hold: 3")
        .replace("max_steps: 3", "max_steps: 5")
    )
    out = tmp_path / "out"
    assert main(["run", str(write(tmp_path, text)), "-o", str(out), "--no-progress"]) == 0
    rows = [r.split(",") for r in (out / "episodes.csv").read_text().splitlines()[1:]]
    assert [r[:4] for r in rows] == [["0", "0", "3", "1"], ["1", "3", "3", "1"]]
    assert [float(r[4]) for r in rows] == pytest.approx([0.2, 0.2])  # |x0 - target|
    assert [float(r[5]) for r in rows] == pytest.approx([0.1, 0.1])
    held = text.replace("hold: 3", "hold: 4")  # inside 3 steps only
    assert (
        main(["run", str(write(tmp_path, held)), "-o", str(out), "--no-progress", "--steps", "12", "--overwrite"]) == 0
    )
    rows = [r.split(",") for r in (out / "episodes.csv").read_text().splitlines()[1:]]
    assert [r[:4] for r in rows] == [["0", "0", "5", "0"], ["1", "5", "5", "0"]]


def test_a_run_into_a_folder_that_holds_a_run_is_refused_unless_overwrite(tmp_path, capsys):
    """One line, exit 2, nothing touched; --overwrite removes the earlier run's files (and only
    those) first; --resume into the folder itself continues from it."""
    path = write(tmp_path, EPISODES.replace("radius: -100", "radius: 1e-9"))
    out = tmp_path / "out"
    assert main(["run", str(path), "-o", str(out), "--no-progress", "--steps", "20"]) == 0
    (out / "notes.txt").write_text("mine")
    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    capsys.readouterr()
    assert main(["run", str(path), "-o", str(out), "--no-progress", "--steps", "20"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "holds an earlier run (episodes.csv" in err and "--overwrite" in err, err
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == before
    (out / "figures" / "old.png").write_bytes(b"x")  # a figure the new run would not draw
    assert main(["run", str(path), "-o", str(out), "--no-progress", "--steps", "20", "--overwrite"]) == 0
    assert (out / "notes.txt").read_text() == "mine" and not (out / "figures" / "old.png").exists()
    assert json.loads((out / "summary.json").read_text())["status"] == "ok"


def test_an_output_without_a_start_value_cannot_be_reset(tmp_path, capsys):
    path = write(
        tmp_path,
        EPISODES.replace("reset: {x0: {low: 0.0, high: 0.5}}", "reset: {x: 1.0}").replace(
            "radius: -100", "radius: 0.1"
        ),
    )
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert "episodes.reset.x: integ.x is an output; only parameters and start values can be reset" in err
    assert err.count("\n") == 1


LOOP = """\
name: loop
step: 0.1
stop: {steps: 3}
components:
  a: {type: test-gain, parameters: {offset: 1.0}}
  b: {type: test-gain, parameters: {gain: 0.5}, step_multiple: 1}
connections: [a.u <- b.y, b.u <- a.y]
"""


def test_validate_reports_algebraic_loops(tmp_path, capsys):
    assert main(["validate", str(write(tmp_path, LOOP))]) == 0
    out = capsys.readouterr().out
    assert "algebraic loop b.y -> a.u, a.y -> b.u (not iterated: set algebraic_loops.iterate)" in out
    assert main(["validate", str(write(tmp_path, LOOP + "algebraic_loops: {iterate: true}\n"))]) == 0
    assert "(iterated to a fixed point)" in capsys.readouterr().out


def test_loop_iteration_from_a_scenario(tmp_path):
    out = tmp_path / "out"
    path = write(tmp_path, LOOP + "algebraic_loops: {iterate: true}\n")
    assert main(["run", str(path), "-o", str(out), "--no-progress"]) == 0
    last = (out / "signals.csv").read_text().splitlines()[-1].split(",")
    assert [float(x) for x in last[1:]] == pytest.approx([2.0, 1.0])


def test_step_rejection_needs_states(tmp_path, capsys):
    path = write(tmp_path, LOOP + "step_rejection: {min_step: 0.01}\n")
    assert main(["validate", str(path)]) == 2
    assert "step_rejection: step rejection needs every slave to save its state; a cannot" in capsys.readouterr().err


def test_a_run_s_last_line_says_what_it_achieved(tmp_path, capsys):
    """With episodes: their number, the fraction reached in the last fifth and the schemata, as the run's
    files say; without, the steps alone."""
    root = ROOT
    out = tmp_path / "planar"
    assert (
        main(
            ["run", str(root / "scenarios" / "beacon_planar.yaml"), "-o", str(out), "--steps", "1500", "--no-progress"]
        )
        == 0
    )
    line = capsys.readouterr().out.strip().splitlines()[-1]
    rows = (out / "episodes.csv").read_text().splitlines()[1:]
    reached = [r.split(",")[3] in ("1", "True", "true") for r in rows]
    tail = reached[-max(1, len(reached) // 5) :]
    summary = json.loads((out / "summary.json").read_text())
    schemata = summary["components"]["learner"]["schemata"]
    clipped = summary["components"]["robot"]["commands_clipped"]["main"]  # the learner's main < 0
    assert not any(n for ch, n in summary["components"]["robot"]["commands_clipped"].items() if ch != "main")
    assert (
        f"({len(rows)} episodes, {100 * sum(tail) / len(tail):.0f} % reached in the last fifth, "
        f"{schemata:.0f} schemata{f', {clipped} commands clipped: robot.main {clipped}' if clipped else ''}) -> {out}/"
        in line
    ), line
    assert summary["reached_last_fifth"] == sum(tail) / len(tail)

    assert (
        main(["run", str(root / "scenarios" / "open_loop_slew.yaml"), "-o", str(tmp_path / "slew"), "--no-progress"])
        == 0
    )
    slew = capsys.readouterr().out.strip().splitlines()[-1]
    assert re.fullmatch(rf"200 steps in [0-9.]+ s -> {re.escape(str(tmp_path / 'slew'))}/", slew), slew


def test_commands_clipped_are_counted_per_channel_and_the_last_line_warns(tmp_path, capsys):
    """The slew's schedule beyond the ranges of two channels (main: [0, 1], yaw: [-1, 1]) from t=1 s on."""
    text = (ROOT / "scenarios" / "open_loop_slew.yaml").read_text()
    text = text.replace("time: [0.0]", "time: [0.0, 1.0]").replace(
        "u: [[0.0, 0.0, 0.0, 1.0]]", "u: [[0.0, 0.0, 0.0, 1.0], [-0.5, 0.0, 0.0, 3.0]]"
    )
    path = tmp_path / "slew.yaml"
    path.write_text(text)
    out = tmp_path / "slew"
    assert main(["run", str(path), "-o", str(out), "--no-progress"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    clipped = summary["components"]["robot"]["commands_clipped"]
    # the steps from t=0.99 s to 2 s: the schedule steps first, the robot's step to t=1 s takes its row of t=1 s
    assert clipped == {"main": 101, "roll": 0, "pitch": 0, "yaw": 101}
    line = capsys.readouterr().out.strip().splitlines()[-1]
    where = r"202 commands clipped: robot\.main 101, robot\.yaw 101"
    assert re.fullmatch(rf"200 steps in [0-9.]+ s \({where}\) -> {re.escape(str(out))}/", line), line


# -- numbers a run can honour: strict types, finite floats, bounded counts (issue 16, point 3) -------------

PLANAR = (ROOT / "scenarios" / "beacon_planar.yaml").read_text()

# (replace this, with that) in scenarios/beacon_planar.yaml -> (the line the error names: the first to start
# with this, field, message)
UNRUNNABLE = {
    "a stop time of more steps than a run takes": (
        ("stop: {steps: 30000}", "stop: {time: 1.0e+308}"),
        "stop:",
        "stop.time",
        "1e+308 s in steps of 0.2 s is more than 2147483647 steps, the most a run takes",
    ),
    "a step so small the steps overflow": (
        ("step: 0.2\nstop: {steps: 30000}", "step: 1.0e-320\nstop: {time: 1.0}"),
        "stop:",
        "stop.time",
        "1.0 s in steps of 1e-320 s is more than 2147483647 steps",
    ),
    "more steps than a run takes": (
        ("stop: {steps: 30000}", "stop: {steps: 2147483648}"),
        "stop:",
        "stop.steps",
        "less than or equal to 2147483647",
    ),
    "a run that ends at an infinite time": (
        ("step: 0.2", "step: 1.0e+305"),
        "stop:",
        "stop.steps",
        "30000 steps of 1e+305 s from t=0.0 end at t=inf, not a finite time",
    ),
    "a string where a number belongs": (
        ("stop: {steps: 30000}", "stop: {steps: '5'}"),
        "stop:",
        "stop.steps",
        "Input should be a valid integer, got '5'",
    ),
    "a bool where a number belongs": (
        ("mass: 10.0", "mass: true"),
        "mass:",
        "components.robot.parameters.mass",
        "Input should be a valid number, got True",
    ),
    "a bool where a count belongs": (
        ("max_steps: 400", "max_steps: false"),
        "max_steps:",
        "episodes.max_steps",
        "Input should be a valid integer, got False",
    ),
    "a float where an int belongs": (
        ("substeps: 4", "substeps: 4.0"),
        "substeps:",
        "components.robot.parameters.substeps",
        "Input should be a valid integer, got 4.0",
    ),
    "substeps a run cannot take": (
        ("substeps: 4", "substeps: 18446744073709551616"),
        "substeps:",
        "components.robot.parameters.substeps",
        "less than or equal to 10000",
    ),
    "an infinite reset bound": (
        ("low: [-1, -1, 0]", "low: [-1, -1, -.inf]"),
        "start_position:",
        "episodes.reset.start_position.low[2]",
        "Input should be a finite number, got -inf",
    ),
    "a reset range no draw can span": (
        ("low: [-12, -12, 0], high: [12, 12, 0]", "low: [-1.0e+308, -12, 0], high: [1.0e+308, 12, 0]"),
        "beacon_position:",
        "episodes.reset.beacon_position",
        "high - low must be a finite number",
    ),
    "a nan radius": (("radius: 1.0", "radius: .nan"), "radius:", "episodes.reach.radius", "finite number, got nan"),
    "an infinite parameter": (
        ("max: 4.0", "max: .inf"),
        "- {name: main",
        "components.robot.parameters.channels[0]",
        "finite",
    ),
    "an integer beyond int64": (
        ("seed: 1", "seed: 9223372036854775808"),
        "seed:",
        "seed",
        "less than 9223372036854775808",
    ),
}


@pytest.mark.parametrize("case", sorted(UNRUNNABLE))
def test_validate_refuses_what_a_run_cannot_honour(tmp_path, capsys, case):
    (old, new), mark, field, message = UNRUNNABLE[case]
    assert PLANAR.count(old) == 1
    text = PLANAR.replace(old, new)
    line = next(i for i, ln in enumerate(text.splitlines(), 1) if ln.strip().startswith(mark))  # where it is
    path = write(tmp_path, text)
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert f"{path}:{line}: {field}" in err and message in err, err


def test_steps_given_on_the_command_line_are_bounded_too(tmp_path, capsys):
    path = write(tmp_path, GOOD)
    assert main(["run", str(path), "-o", str(tmp_path / "o"), "--steps", str(2**31), "--no-progress"]) == 2
    assert capsys.readouterr().err == "astrobaby: error: --steps must be in 1..2147483647, got 2147483648\n"


def test_a_float_in_exponent_form_is_a_float(tmp_path):
    """YAML 1.2: ``1e-4`` is a number (PyYAML alone would read it as the string '1e-4')."""
    text = GOOD.replace("stop: {time: 1.0}", "stop: {time: 1e0}") + "algebraic_loops: {tolerance: 1e-12}\n"
    scenario = load_scenario(write(tmp_path, text))
    assert scenario.spec.stop.time == 1.0 and scenario.spec.algebraic_loops.tolerance == 1e-12
    with pytest.raises(ScenarioError, match=r":4: stop.time: Input should be a valid number, got '1e0'$"):
        load_scenario(write(tmp_path, GOOD.replace("stop: {time: 1.0}", "stop: {time: '1e0'}")))
