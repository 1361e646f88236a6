"""A run's results folder as the analysis reads it: ``summary.json``, ``episodes.csv``, ``kb.sqlite``.

``analysis`` reads results files and the knowledge base, never the running
objects.  Every problem with a folder is a :class:`RunDirError` (one line:
which file, what is wrong), which the CLI prints as ``astrobaby: error: ...``
with exit code 2.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from astrobaby.cosim.errors import AstrobabyError

__all__ = [
    "RunDirError",
    "check_run",
    "read_summary",
    "read_json_object",
    "read_episodes",
    "knowledge_bases",
    "finite",
    "fmt",
]


class RunDirError(AstrobabyError, ValueError):
    """A results folder (or a file in it) that cannot be read."""


def check_run(path: Path) -> Path:
    """``path`` as a results folder of ``astrobaby run``; :class:`RunDirError` unless it is one."""
    path = Path(path)
    if not path.is_dir():
        raise RunDirError(f"{path}: no such results folder")
    if not (path / "summary.json").is_file():
        raise RunDirError(
            f"{path}: not an astrobaby results folder (no summary.json; make one with `astrobaby run SCENARIO -o DIR`)"
        )
    return path


def read_summary(run: Path) -> dict[str, Any]:
    """The run's ``summary.json`` as a dict."""
    return read_json_object(Path(run) / "summary.json")


def read_json_object(path: Path) -> dict[str, Any]:
    """A JSON file holding an object, as a dict; :class:`RunDirError` naming the file (and line) if not."""
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise RunDirError(f"{path}: cannot be read ({exc})") from None
    except json.JSONDecodeError as exc:
        raise RunDirError(f"{path}:{exc.lineno}: not valid JSON ({exc.msg})") from None
    if not isinstance(summary, dict):
        raise RunDirError(f"{path}: must hold a JSON object, got {type(summary).__name__}")
    return summary


def read_episodes(run: Path) -> dict[str, np.ndarray] | None:
    """``episodes.csv`` as columns of floats, or None when the run has no episodes.

    None also when the file holds a header only (no episode finished).  A cell
    that is not a number is a :class:`RunDirError` naming the line and column.
    """
    path = Path(run) / "episodes.csv"
    if not path.is_file():
        return None
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    if len(rows) < 2:
        return None
    header = rows[0]
    values = []
    for line, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise RunDirError(f"{path}:{line}: {len(row)} cells for {len(header)} columns")
        try:
            values.append([float(v) for v in row])
        except ValueError:
            bad = next(c for c, v in zip(header, row) if not _is_float(v))
            raise RunDirError(f"{path}:{line}: column {bad}: not a number") from None
    table = np.array(values, dtype=float)
    return {name: table[:, i] for i, name in enumerate(header)}


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def knowledge_bases(run: Path) -> list[Path]:
    """The knowledge bases in the folder (``*.sqlite``, ``kb.sqlite`` first)."""
    found = sorted(Path(run).glob("*.sqlite"), key=lambda p: (p.name != "kb.sqlite", p.name))
    return [p for p in found if p.is_file()]


def finite(values: np.ndarray) -> np.ndarray:
    """The finite entries of ``values``."""
    return values[np.isfinite(values)]


def fmt(value: Any) -> str:
    """A value for a table: 4 significant digits for floats, '-' for None or NaN."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, (list, tuple)):
        return ", ".join(fmt(v) for v in value)
    if isinstance(value, dict):
        return "; ".join(
            f"{k}: {json.dumps(v, default=str) if isinstance(v, dict) else fmt(v)}" for k, v in value.items()
        )
    return str(value)
