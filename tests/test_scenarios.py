"""The scenarios shipped in scenarios/: each validates; the open-loop ones match analytic values; the paper's
experiments and the dynamic worlds say what they test and run."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from astrobaby.cosim.cli import main

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"


def last_row(path: Path) -> dict[str, float]:
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: float(v) for k, v in rows[-1].items()}


@pytest.mark.parametrize("scenario", sorted(p.name for p in SCENARIOS.glob("*.yaml")))
def test_every_shipped_scenario_validates(scenario, capsys, built_root):
    path = SCENARIOS / scenario
    if "fmus/build/" in path.read_text():  # our plant FMUs (C, exported): validate next to builds of them
        path = built_root / "scenarios" / scenario
    assert main(["validate", str(path)]) == 0
    assert ": ok (" in capsys.readouterr().out


def test_open_loop_slew_turns_by_half_alpha_t_squared(tmp_path):
    assert main(["run", str(SCENARIOS / "open_loop_slew.yaml"), "-o", str(tmp_path), "--no-progress"]) == 0
    row = last_row(tmp_path / "signals.csv")
    assert row["time"] == pytest.approx(2.0, abs=1e-12)
    expected = 0.5 * (0.2 / 2.5) * 2.0**2  # tau = 0.2 N m, Izz = 2.5 kg m^2
    assert abs(row["robot.rotation[2]"] / expected - 1) < 1e-6
    assert row["robot.rotation[0]"] == 0.0 and row["robot.rotation[1]"] == 0.0


def test_open_loop_translate_moves_by_half_a_t_squared(tmp_path):
    assert main(["run", str(SCENARIOS / "open_loop_translate.yaml"), "-o", str(tmp_path), "--no-progress"]) == 0
    row = last_row(tmp_path / "signals.csv")
    expected = 0.5 * (2.0 / 10.0) * 5.0**2  # F = 2 N, m = 10 kg
    assert abs(row["robot.position[0]"] / expected - 1) < 1e-6
    assert row["robot.distance"] == pytest.approx(20.0 - expected, rel=1e-9)


# -- the paper's experiments and the dynamic worlds (docs/experiments.md) --------

PAPER_CASES = {"paper_plane_case1": (0, False), "paper_plane_case2": (1000, False), "paper_plane_case3": (1000, True)}
#: the 3-D family: the learner's generalization and pruning blocks, beyond beacon.yaml's
PAPER_3D_CASES = {
    "paper_3d_case1": ({"min_schemata": 100, "judge_after": 30}, {"bayes": False}),
    "paper_3d_case2": ({"random_moves": 1000}, {"bayes": False}),
    "paper_3d_case3": ({"random_moves": 1000}, {"bayes": True}),
}
WORLDS = ["moving_beacon", "currents", "obstacles", "low_visibility"]


def spec(name: str) -> dict:
    return yaml.safe_load((SCENARIOS / f"{name}.yaml").read_text())


def columns(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


@pytest.mark.parametrize("name", [*PAPER_CASES, *PAPER_3D_CASES, *WORLDS])
def test_each_experiment_says_what_it_tests_and_runs_a_few_hundred_steps(tmp_path, name):
    text = (SCENARIOS / f"{name}.yaml").read_text()
    header = text[: text.index("\nname:")]
    assert all(line.startswith("#") for line in header.splitlines())
    assert "What it tests" in header and "How to read it" in header
    out = tmp_path / name
    assert main(["run", str(SCENARIOS / f"{name}.yaml"), "-o", str(out), "--no-progress", "--steps", "300"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "ok" and summary["steps"] == 300
    with open(out / "episodes.csv", newline="") as f:
        header_row = next(csv.reader(f))
    assert {"distance_per_step", "t_optimal", "n_schemata", "n_killed"} <= set(header_row)
    if name == "obstacles":
        assert "collisions" in header_row


@pytest.mark.parametrize("name", PAPER_CASES)
def test_the_paper_cases_differ_from_beacon_planar_only_in_their_knobs(name):
    case, planar = spec(name), spec("beacon_planar")
    random_moves, pruning = PAPER_CASES[name]
    learner = case["components"]["learner"]["parameters"]
    assert learner.pop("generalization") == {"random_moves": random_moves, "min_schemata": 100}  # 100: else
    # the first generalization would wait longer than case 2's random moves
    assert learner.pop("preset") == "plane-v1"  # from 100 schemata the defaults learn less (docs/notebook.md)
    assert learner.pop("pruning", {"bayes": False}) == {"bayes": pruning}
    assert learner == planar["components"]["learner"]["parameters"]
    for key in ("components", "name", "description"):
        case.pop(key), planar.pop(key)
    assert case == planar
    assert spec(name)["components"]["robot"] == spec("beacon_planar")["components"]["robot"]


@pytest.mark.parametrize("name", PAPER_3D_CASES)
def test_the_3d_paper_cases_are_beacon_yaml_with_the_cases_knobs(name):
    case, beacon = spec(name), spec("beacon")
    generalization, pruning = PAPER_3D_CASES[name]
    learner = case["components"]["learner"]["parameters"]
    assert learner.pop("generalization") == generalization
    # measured before beacon.yaml's first generalization waited for 6000 schemata: the defaults' 3000
    assert beacon["components"]["learner"]["parameters"].pop("generalization") == {"min_schemata": 6000}
    assert learner.pop("pruning", None) == pruning
    for key in ("name", "description"):
        case.pop(key), beacon.pop(key)
    assert case == beacon


def test_the_moving_beacon_drifts_at_its_velocity(tmp_path):
    out = tmp_path / "m"
    assert main(["run", str(SCENARIOS / "moving_beacon.yaml"), "-o", str(out), "--no-progress", "--steps", "200"]) == 0
    s = columns(out / "signals.csv")
    dt = np.diff(s["time"])
    v = spec("moving_beacon")["components"]["robot"]["parameters"]["beacon"]["velocity"]
    for i in range(3):
        np.testing.assert_allclose(np.diff(s[f"robot.beacon[{i}]"]), v[i] * dt, atol=1e-12)


def test_low_visibility_sensors_are_noisy(tmp_path):
    out = tmp_path / "lv"
    assert main(["run", str(SCENARIOS / "low_visibility.yaml"), "-o", str(out), "--no-progress", "--steps", "200"]) == 0
    s = columns(out / "signals.csv")
    residual = s["robot.sensors[0]"] - s["robot.distance"]
    sigma = spec("low_visibility")["components"]["robot"]["parameters"]["sensors"]["distance"]["noise"]
    assert 0.5 * sigma < np.median(np.abs(residual)) < 2.0 * sigma  # |N(0, sigma)| has median 0.67 sigma
