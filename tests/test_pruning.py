"""Bayes-estimator pruning acts (the paper's case 3): a killed schema's commands are no longer the
typical commands of its situation, so that a kill changes what the learner does (the knowledge base
keeps the killed rules: tests/test_controller_mechanisms.py)."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest
import yaml
from runs import rows, run

from astrobaby.controller.typical import TypicalActions

ROOT = Path(__file__).resolve().parent.parent
STEPS = 14000


def scenario(folder: Path) -> Path:
    """beacon.yaml (seed 2: its first kill at step 6 993, the first command a kill changes at 13 240; on seed 1
    the first is at 23 335, 2026-12-25, with the plan refined within the met fifth) with pruning on, judged
    early enough that kills come within STEPS."""
    spec = yaml.safe_load((ROOT / "scenarios" / "beacon.yaml").read_text())
    spec["seed"] = 2
    learner = spec["components"]["learner"]["parameters"]
    learner.pop("generalization")  # the first generalization over the defaults' 3000 schemata, not 6000
    learner["pruning"] = {"bayes": True, "min_trials": 3, "kill_threshold": 0.45}
    path = folder / "pruned.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))  # key order kept: it orders the episodes' draws
    return path


@pytest.fixture(scope="module")
def pruned(tmp_path_factory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("pruned")
    path = scenario(folder)
    run(path, folder / "run", STEPS)
    return path, folder / "run"


def first_kill(run_dir: Path) -> int | None:
    db = sqlite3.connect(run_dir / "kb.sqlite")
    try:
        return db.execute("SELECT MIN(step) FROM events WHERE kind = 'schema killed'").fetchone()[0]
    finally:
        db.close()


def first_difference(a: Path, b: Path) -> float | None:
    """The time of the first recorded row where the two runs' signals differ."""
    for x, y in zip(rows(a / "signals.csv"), rows(b / "signals.csv")):
        if x != y:
            return float(x["time"])
    return None


def test_a_kill_changes_what_the_learner_does(pruned, tmp_path, monkeypatch):
    path, out = pruned
    monkeypatch.setattr(TypicalActions, "bar", lambda self, cell, levels: None)  # kills that do not act
    run(path, tmp_path / "inert", STEPS)
    killed = first_kill(out)
    assert killed is not None and first_kill(tmp_path / "inert") == killed  # the same kills, up to the first
    t = first_difference(out, tmp_path / "inert")
    assert t is not None, "the kills changed no command"
    assert t / 0.2 > killed  # nothing differs before a schema is killed
