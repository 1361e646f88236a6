"""``astrobaby sweep``: runs as Dask tasks in worker processes, each the run ``astrobaby run`` makes."""

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from policies import random_policy

from astrobaby.cosim.cli import main

ROOT = Path(__file__).resolve().parent.parent
PLANAR = ROOT / "scenarios" / "beacon_planar.yaml"


def rows(out: Path) -> list[dict]:
    with open(out / "sweep.csv", newline="") as f:
        return list(csv.DictReader(f))


def test_each_run_on_a_local_cluster_of_two_workers_is_the_run_done_alone(tmp_path, capsys):
    """4 runs (2 seeds, the case and its random baseline) on 2 worker processes: each episodes.csv is
    byte-identical to ``astrobaby run`` of the same scenario and seed.  (And the time-optimal law on the
    same seeds, which reaches the beacon.)"""
    sweep = tmp_path / "s.yaml"
    sweep.write_text(f"scenario: {PLANAR}\nseeds: [1, 2]\nsteps: 1500\nbaselines: [random, time-optimal]\n")
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "-o", str(out), "--workers", "2", "--no-progress"]) == 0
    assert "6 runs (6 run, 0 finished before, 0 failed)" in capsys.readouterr().out
    random_scenario = tmp_path / "random.yaml"
    random_scenario.write_text(random_policy(PLANAR.read_text()))  # the learner's parameters kept: same run
    for seed in (1, 2):
        for case, scenario in (("beacon_planar", PLANAR), ("random", random_scenario)):
            alone = tmp_path / f"alone-{case}-{seed}"
            argv = ["run", str(scenario), "--seed", str(seed), "--steps", "1500", "-o", str(alone), "--no-progress"]
            assert main(argv) == 0
            swept = (out / "runs" / case / str(seed) / "episodes.csv").read_bytes()
            assert swept.count(b"\n") > 3
            assert swept == (alone / "episodes.csv").read_bytes(), (case, seed)
    table = rows(out)
    assert [(r["case"], r["baseline"], r["seed"], r["status"]) for r in table] == [
        ("beacon_planar", "", "1", "ok"),
        ("random", "random", "1", "ok"),
        ("time-optimal", "time-optimal", "1", "ok"),
        ("beacon_planar", "", "2", "ok"),
        ("random", "random", "2", "ok"),
        ("time-optimal", "time-optimal", "2", "ok"),
    ]
    assert all(float(r["reached_last_fifth"]) == 1.0 for r in table if r["baseline"] == "time-optimal")
    for r in table:  # the ratio is the case's distance per step over its random baseline's, same seed
        if r["baseline"] == "":
            base = next(b for b in table if b["baseline"] == "random" and b["seed"] == r["seed"])
            expected = float(r["distance_per_step_last_fifth"]) / float(base["distance_per_step_last_fifth"])
            assert float(r["ratio_to_random"]) == pytest.approx(expected, rel=1e-12)
        else:
            assert r["ratio_to_random"] == ""
    meta = json.loads((out / "sweep.json").read_text())
    assert meta["workers"] == 2 and meta["finished"] is not None
    assert (out / "summary.csv").is_file() and (out / "figures" / "learning_curves.png").is_file()


def scenario_of_an_fmu(tmp_path: Path, fmu: Path) -> Path:
    path = tmp_path / "d.yaml"
    path.write_text(
        f"name: d\nstep: 0.01\nstop: {{steps: 30}}\ncomponents:\n  d: {{type: fmu, parameters: {{fmu: {fmu}}}}}\n"
    )
    return path


def summary_line(text: str) -> str:
    return next(line for line in text.splitlines() if " runs (" in line)


def test_a_failing_run_is_listed_and_the_others_go_on_and_a_second_sweep_runs_only_what_did_not_finish(
    tmp_path, capsys, build_fmu
):
    scenario = scenario_of_an_fmu(tmp_path, build_fmu("discard", 2))
    sweep = tmp_path / "s.yaml"
    sweep.write_text(
        f"scenario: {scenario}\nseeds: [1, 2]\ngrid:\n  components.d.parameters.start.h_max: [1.0, 0.001]\n"
    )
    out = tmp_path / "out"
    argv = ["sweep", str(sweep), "-o", str(out), "--workers", "2", "--no-progress"]
    assert main(argv) == 1  # a run failed
    captured = capsys.readouterr()
    assert "4 runs (4 run, 0 finished before, 2 failed)" in summary_line(captured.out)
    failures = [line for line in captured.err.splitlines() if "failed (" in line]
    assert len(failures) == 2
    assert all("h_max=0.001" in line and "discard" in line for line in failures), failures
    table = rows(out)
    assert sorted((r["case"], r["status"]) for r in table) == [
        ("h_max=0.001", "failed"),
        ("h_max=0.001", "failed"),
        ("h_max=1.0", "ok"),
        ("h_max=1.0", "ok"),
    ]
    assert all("discard" in r["error"] for r in table if r["status"] == "failed")
    finished = out / "runs" / "h_max=1.0" / "1" / "summary.json"
    stamp = finished.stat().st_mtime_ns
    killed = out / "runs" / "h_max=1.0" / "2" / "summary.json"  # as if killed half-way
    killed.write_text(killed.read_text().replace('"status": "ok"', '"status": "running"'))
    assert main(argv) == 1
    assert "4 runs (3 run, 1 finished before, 2 failed)" in summary_line(capsys.readouterr().out)
    assert finished.stat().st_mtime_ns == stamp  # not run again
    assert json.loads(killed.read_text())["status"] == "ok"  # redone


@pytest.mark.parametrize(
    ("text", "line", "message"),
    [
        (
            "grid:\n  components.lerner.parameters.min_schemata: [100]\n",
            4,
            "has no component 'lerner' (it has: robot, learner)",
        ),
        ("grid:\n  components.learner.parameters.generalization.min_schemata: [100, abc]\n", 4, "valid integer"),
        ("grid:\n  components.learner.parameters.pruning.kill_threshold: [0.5, 2]\n", 4, "less than or equal to 1"),
        ("zip:\n  components.learner.parameters.generalization.fuzy: [0.5]\n", 4, "fuzy"),
        ("grid:\n  learner.nope: [1]\n", 4, "learner: unknown field"),  # a field the override made, not the scenario's
        ("grid:\n  components.learner.parameters.nope.deeper: [1]\n", 4, "parameters.nope: unknown field"),
        ("baselines: [random, randm]\n", 3, "'random', 'time-optimal' or 'lqr'"),
        ("zip:\n  episodes.max_steps: [1, 2]\n  seed: [1]\n", 3, "of one length"),
        ("grid:\n  components.learner.parameters.generalization.min_schemata: []\n", 4, "at least one value"),
    ],
)
def test_a_bad_sweep_file_is_one_line_with_its_place_and_nothing_runs(tmp_path, capsys, text, line, message):
    sweep = tmp_path / "s.yaml"
    sweep.write_text(f"scenario: {PLANAR}\nseeds: [1]\n" + text)
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "-o", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith(f"astrobaby: error: {sweep}:{line}: "), err
    assert message in err
    assert not out.exists()
    assert main(["validate", str(sweep)]) == 2  # validate checks a sweep file as the sweep does
    assert capsys.readouterr().err.strip() == err


def test_validate_checks_a_sweep_file_and_says_what_it_would_run(tmp_path, capsys):
    sweep = tmp_path / "s.yaml"
    sweep.write_text(
        f"scenario: {PLANAR}\nseeds: [1, 2]\ngrid:\n  episodes.max_steps: [300, 400]\nbaselines: [random]\n"
    )
    assert main(["validate", str(sweep)]) == 0
    assert (
        capsys.readouterr().out.strip() == f"{sweep}: ok (a sweep: 4 cases on 2 seeds, 8 runs)"
    )  # a random baseline per max_steps
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.yaml"]  # nothing ran, nothing was written


def test_seeds_and_steps_from_the_command_line(tmp_path, capsys):
    sweep = tmp_path / "s.yaml"
    sweep.write_text(f"scenario: {PLANAR}\nseeds: {{from: 1, to: 20}}\n")
    assert main(["sweep", str(sweep), "--seeds", "5:1"]) == 2
    assert "--seeds 5:1" in capsys.readouterr().err
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "-o", str(out), "--seeds", "3", "--steps", "400", "--no-progress"]) == 0
    (row,) = rows(out)
    assert row["seed"] == "3" and row["status"] == "ok"
    assert json.loads((out / "runs" / "beacon_planar" / "3" / "summary.json").read_text())["steps"] == 400


def test_a_sweep_through_a_dask_scheduler_and_a_worker_started_apart(tmp_path, capsys):
    """Real ``dask scheduler`` and ``dask worker`` processes on loopback; the sweep goes through
    ``--scheduler`` and its worker writes the runs into the shared folder."""
    dask = Path(sys.executable).with_name("dask")
    file = tmp_path / "scheduler.json"
    env = {**os.environ, "DASK_DISTRIBUTED__WORKER__DAEMON": "False"}
    started = []
    try:
        started.append(
            subprocess.Popen(
                [str(dask), "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard"]
                + ["--scheduler-file", str(file)],
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                env=env,
                start_new_session=True,
            )
        )
        deadline = time.monotonic() + 60
        while not file.exists() or not file.read_text().strip():
            assert time.monotonic() < deadline, "the scheduler did not start"
            time.sleep(0.2)
        address = json.loads(file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        started.append(
            subprocess.Popen(
                [str(dask), "worker", address, "--nworkers", "1", "--nthreads", "1", "--no-dashboard"],
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                env=env,
                start_new_session=True,
            )
        )
        sweep = tmp_path / "s.yaml"
        sweep.write_text(f"scenario: {PLANAR}\nseeds: [1]\nsteps: 600\nbaselines: [random]\n")
        out = tmp_path / "out"
        assert main(["sweep", str(sweep), "-o", str(out), "--scheduler", address, "--no-progress"]) == 0
        assert [r["status"] for r in rows(out)] == ["ok", "ok"]
        meta = json.loads((out / "sweep.json").read_text())
        assert meta["scheduler"] == address
        summary = json.loads((out / "runs" / "beacon_planar" / "1" / "summary.json").read_text())
        assert summary["status"] == "ok" and summary["steps"] == 600
    finally:
        for p in reversed(started):
            os.killpg(p.pid, signal.SIGTERM)
        for p in started:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
    assert all(p.poll() is not None for p in started)


def test_a_scheduler_that_does_not_answer_is_one_line(tmp_path, capsys):
    sweep = tmp_path / "s.yaml"
    sweep.write_text(f"scenario: {PLANAR}\nseeds: [1]\nsteps: 10\n")
    argv = ["sweep", str(sweep), "-o", str(tmp_path / "o"), "--scheduler", "tcp://127.0.0.1:9", "--no-progress"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--scheduler tcp://127.0.0.1:9" in err, err


def test_analyze_on_a_sweep_s_folder_points_at_its_runs(tmp_path, capsys):
    (tmp_path / "sweep.json").write_text("{}")
    assert main(["analyze", str(tmp_path)]) == 2
    assert "a sweep's folder; analyze one of its runs" in capsys.readouterr().err


def test_cases_grid_and_zip_make_the_cases_and_cases_share_a_baseline_that_would_be_the_same(tmp_path):
    from astrobaby.sweep.spec import load_sweep

    sweep = tmp_path / "s.yaml"
    sweep.write_text(
        f"""cases:
  one: {{scenario: {ROOT}/scenarios/paper_plane_case1.yaml}}
  two: {{scenario: {ROOT}/scenarios/paper_plane_case2.yaml, overrides: {{components.robot.parameters.mass: 12.0}}}}
seeds: {{from: 2, to: 4}}
grid:
  components.learner.parameters.generalization.min_schemata: [100, 200]
zip:
  components.learner.parameters.bootstrap.hold: [1, 2]
  episodes.max_steps: [300, 400]
baselines: [random, lqr]
"""
    )
    s = load_sweep(sweep)
    assert s.seeds == [2, 3, 4]
    learners = [c.name for c in s.cases if c.baseline is None]
    assert learners == [
        f"{base}+min_schemata={m}+hold={h}+max_steps={n}"
        for base in ("one", "two")
        for m in (100, 200)
        for h, n in ((1, 300), (2, 400))
    ]
    # a baseline does not depend on the learner's settings (min_schemata), but on the robot (the mass of
    # case two), the episodes (max_steps) and, for the random policy, its hold: one per base and zip entry,
    # named after the first case that makes it
    baselines = sorted(c.name for c in s.cases if c.baseline is not None)
    assert baselines == sorted(
        f"{law}-{base}+min_schemata=100+hold={h}+max_steps={n}"
        for law in ("random", "lqr")
        for base in ("one", "two")
        for h, n in ((1, 300), (2, 400))
    )
    for case in s.cases:
        if case.baseline is None:
            random = s.case(case.random)
            assert random.data["episodes"]["max_steps"] == case.data["episodes"]["max_steps"]
    two = s.case("two+min_schemata=200+hold=2+max_steps=400")
    assert two.overrides == {
        "components.robot.parameters.mass": 12.0,
        "components.learner.parameters.generalization.min_schemata": 200,
        "components.learner.parameters.bootstrap.hold": 2,
        "episodes.max_steps": 400,
    }
    assert two.scenario.spec.components["robot"].parameters["mass"] == 12.0
    assert len(s.jobs()) == 3 * len(s.cases)
    s.cleanup()


def test_an_error_in_a_case_s_override_names_its_line_in_the_sweep_file(tmp_path, capsys):
    sweep = tmp_path / "s.yaml"
    sweep.write_text(
        f"cases:\n  a: {{scenario: {PLANAR}}}\n  b:\n    scenario: {PLANAR}\n    overrides:\n"
        "      components.robot.parameters.mass: -1\nseeds: [1]\n"
    )
    assert main(["sweep", str(sweep), "-o", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"astrobaby: error: {sweep}:6: components.robot.parameters.mass: "), err


@pytest.mark.parametrize(
    ("name", "cases"),
    [
        ("paper_plane_cases.yaml", ["case1", "case2", "case3", "random"]),  # the three cases share one random baseline
        ("beacon_seeds.yaml", ["beacon", "random"]),
        ("beacon_permuted.yaml", [f"channel_permutation={k}" for k in range(1, 6)]),
        ("review_off.yaml", [f"channel_permutation={k}+progress_window=null" for k in ("null", 1, 2, 3, 4, 5)]),
        ("v2_acceptance.yaml", ["beacon", "planar", "random-beacon", "random-planar"]),
        (  # each permutation meets its own random baseline (the permutation is part of the scenario)
            "v2_acceptance_permuted.yaml",
            [f"{who}channel_permutation={k}" for who in ("", "random-") for k in range(1, 6)],
        ),
    ],
)
def test_the_sweep_files_of_the_project_load(name, cases):
    from astrobaby.sweep.spec import load_sweep

    s = load_sweep(ROOT / "scenarios" / "sweeps" / name)
    assert [c.name for c in s.cases] == cases
    learners = [c for c in s.cases if c.baseline is None]
    if "random" in s.spec.baselines:  # (beacon_permuted.yaml compares reach only, and says so)
        assert all(
            c.random in cases and c.random.startswith("random") for c in learners
        )  # each meets its random policy
    else:
        assert all(c.random is None for c in learners)
    s.cleanup()


def test_a_run_that_an_fmu_ends_is_finished_and_not_run_again(tmp_path, capsys, build_fmu):
    """FMI termination is a normal end: the run is ok in sweep.csv, and a second sweep skips it."""
    scenario = scenario_of_an_fmu(tmp_path, build_fmu("ode", 2, variant="terminate"))
    sweep = tmp_path / "s.yaml"
    sweep.write_text(f"scenario: {scenario}\nseeds: [1]\n")
    out = tmp_path / "out"
    argv = ["sweep", str(sweep), "-o", str(out), "--workers", "1", "--no-progress"]
    assert main(argv) == 0
    assert [r["status"] for r in rows(out)] == ["ok"]
    assert json.loads((out / "runs" / "d" / "1" / "summary.json").read_text())["status"] == "terminated"
    capsys.readouterr()
    assert main(argv) == 0
    assert "1 runs (0 run, 1 finished before, 0 failed)" in summary_line(capsys.readouterr().out)


def test_a_random_baseline_keeps_the_learners_bootstrap_with_its_preset_resolved(tmp_path):
    """beacon_3d.yaml's preset (space-v1) explores with doublets: so does its random baseline, which
    keeps no other learner setting (cases that differ elsewhere share it)."""
    from astrobaby.sweep.spec import load_sweep

    sweep = tmp_path / "s.yaml"
    sweep.write_text(f"scenario: {ROOT}/scenarios/beacon_3d.yaml\nseeds: [1]\nbaselines: [random]\n")
    s = load_sweep(sweep)
    (random,) = [c for c in s.cases if c.baseline == "random"]
    params = random.data["components"]["learner"]["parameters"]
    assert params["bootstrap"] == {"explore": "doublet", "hold": 1}
    assert "preset" not in params and "perception" not in params
