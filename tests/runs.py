"""Runs of the learning tests through the command line, and their CSV files and knowledge bases read back."""

from __future__ import annotations

import csv
import sqlite3
from pathlib import Path

import yaml

from astrobaby.cosim.cli import main


def run(path: Path, out: Path, steps: int, *more: str) -> None:
    """``astrobaby run PATH -o OUT --steps STEPS`` (and ``more``), which must succeed."""
    assert main(["run", str(path), "-o", str(out), "--steps", str(steps), "--no-progress", *more]) == 0


def rows(path: Path) -> list[dict]:
    """A CSV file's rows as dictionaries."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def kb_rows(path: Path) -> dict[str, list]:
    """The rows of a knowledge base's tables of knowledge, sorted (the order they were written in aside)."""
    db = sqlite3.connect(path)
    try:
        tables = ("levels", "goal_links", "schemata", "typical", "explored", "trials")
        return {t: sorted(db.execute(f"SELECT * FROM {t}").fetchall(), key=repr) for t in tables}
    finally:
        db.close()


def rewritten(scenario: Path, folder: Path, out: Path) -> None:
    """A learner of ``scenario`` resumed from ``folder``'s knowledge base into ``out`` -- which writes the
    whole chain at its first snapshot -- writes the same rows as the run did, a change at a time."""
    from astrobaby.controller import schema_learner

    params = yaml.safe_load(scenario.read_text())["components"]["learner"]["parameters"]
    learner = schema_learner("learner", {**params, "run_dir": str(out), "resume": str(folder)})
    learner.setup(0.0)
    learner.terminate()  # its first snapshot: the whole chain, into its copy of the knowledge base
    assert kb_rows(out / "kb.sqlite") == kb_rows(folder / "kb.sqlite")
