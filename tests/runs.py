"""Runs of the learning tests through the command line, and their CSV files read back."""

from __future__ import annotations

import csv
from pathlib import Path

from astrobaby.cosim.cli import main


def run(path: Path, out: Path, steps: int, *more: str) -> None:
    """``astrobaby run PATH -o OUT --steps STEPS`` (and ``more``), which must succeed."""
    assert main(["run", str(path), "-o", str(out), "--steps", str(steps), "--no-progress", *more]) == 0


def rows(path: Path) -> list[dict]:
    """A CSV file's rows as dictionaries."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))
