"""The knowledge base's records, checked as they are read back (:func:`~astrobaby.controller.store.restore`).

A knowledge base is hours of experience, and its file can be damaged (a disk, an editor, a copy cut
short).  SQLite's own check (:func:`~astrobaby.controller.knowledge.check_file`) sees the pages and
the tables; these see the values: every record a snapshot writes must be there, of its type and
size, before the learner takes it.  A damaged value is refused as :class:`Damaged`, naming its
table, row and column -- not found by the first step that uses it, nor written back by the last.
"""

from __future__ import annotations

import json
import math
import sqlite3
import struct
from functools import cache
from itertools import chain
from typing import Any

import numpy as np

from .generalization import Feature

__all__ = ["Damaged", "Record", "check_meta", "pack_grid"]

#: feature kinds and how many percept channels each is made of
_ARITY = {"channel": 1, "delta": 1, "sum": 2, "difference": 2, "product": 2, "ratio": 2}
#: largest integer SQLite stores
_INT_MAX = 2**63 - 1


@cache
def _packer(count: int) -> struct.Struct:
    return struct.Struct(f"<{count}d")


def pack_grid(values: list[list[float]] | np.ndarray) -> bytes:
    """A grid of numbers (the experience statistics of a cell: a list or array row per channel) as the
    knowledge base keeps it since version 3, or an array of any shape (a schema's mean percept, since
    version 5): little-endian float64, row after row -- exact, and written many times faster than their
    text."""
    if isinstance(values, np.ndarray):
        return values.astype("<f8", order="C", copy=False).tobytes()
    return _packer(len(values) * len(values[0])).pack(*chain.from_iterable(values))


@cache
def _trial_packer(percept_size: int, action_size: int) -> struct.Struct:
    return struct.Struct(f"<{2 * percept_size}d{action_size}q{action_size}?")


def pack_trial(trial: tuple) -> bytes:
    """A remembered step ``(percept, context, command levels, random)`` as the knowledge base keeps it since
    version 5: the percept's and the context's float64, the levels' int64 and the random flags' bytes,
    little-endian."""
    percept, context, levels, random = trial
    packer = _trial_packer(len(percept), len(levels))
    return packer.pack(*percept.tolist(), *context.tolist(), *levels, *random.tolist())


class Damaged(ValueError):
    """A record that is not what a snapshot writes: ``levels 2: plan_c is "[1", not ...``."""


def _number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _numbers(x: Any, n: int | None = None) -> bool:
    return isinstance(x, list) and (n is None or len(x) == n) and all(map(_number, x))


def _count(x: Any) -> bool:
    return isinstance(x, int) and not isinstance(x, bool) and 0 <= x <= _INT_MAX


def _ints(x: Any, n: int) -> bool:
    return isinstance(x, list) and len(x) == n and all(isinstance(i, int) and not isinstance(i, bool) for i in x)


def _grid(x: Any, rows: int, columns: int) -> bool:
    return isinstance(x, list) and len(x) == rows and all(_numbers(r, columns) for r in x)


def _short(value: Any) -> str:
    text = " ".join(json.dumps(value, default=repr).split())
    return text if len(text) <= 60 else text[:57] + "..."


def check_meta(meta: dict[str, Any], percept_size: int, action_size: int, levels: int) -> None:
    """:class:`Damaged` unless ``meta`` holds every record a snapshot of a learner with levels writes,
    of its type and size (``levels``: command levels per channel)."""
    by_level = lambda ok: lambda x: isinstance(x, dict) and all(map(ok, x.values()))  # noqa: E731
    flags = lambda c: isinstance(c, list) and len(c) == action_size and all(isinstance(b, bool) for b in c)  # noqa: E731
    wanted = {
        **dict.fromkeys(("percept_size", "action_size", "step", "killed", "next_id", "next_level"), _count),
        **dict.fromkeys(("quanta", "change_quanta"), lambda x: x is None or _numbers(x, percept_size)),
        "scales": by_level(_number),
        "fine": by_level(_number),
        "commands": by_level(lambda c: c is None or flags(c)),
        "quiet_sq": by_level(lambda sq: _grid(sq, action_size, levels)),
    }
    later = {  # records of later mechanisms: a knowledge base made before them lacks them
        "goal_ahead": lambda x: isinstance(x, bool),
        "within": by_level(_count),
        "bangbang": by_level(lambda c: isinstance(c, list) and len(c) == 2 and all(map(_count, c))),
        "excluded": by_level(flags),
        "progress": by_level(
            lambda r: (
                isinstance(r, dict)
                and _numbers(r.get("record"))
                and _count(r.get("steps"))
                and _count(r.get("met"))
                and (r.get("shares") is None or _numbers(r["shares"], action_size + 1))
            )
        ),
    }
    for key, ok in {**wanted, **later}.items():
        if key not in meta and key in later:
            continue
        if key not in meta:
            raise Damaged(f"no meta {key}")
        if not ok(meta[key]):
            raise Damaged(f"meta {key} is {_short(meta[key])}")
    if (meta["quanta"] is None) != (meta["change_quanta"] is None):  # calibration sets both at once
        raise Damaged(f"meta quanta is {_short(meta['quanta'])}, change_quanta {_short(meta['change_quanta'])}")


class Record:
    """One row of a table, its columns read with their type and size checked."""

    def __init__(self, table: str, row: sqlite3.Row):
        self.row = row
        keys = row.keys()
        if "id" in keys:
            self.where = f"{table} {row['id']}"
        elif "seq" in keys:
            self.where = f"{table} {row['seq']}"
        else:
            self.where = f"{table} of level {row['level']}, {row['key' if 'key' in keys else 'row']}"

    def _bad(self, column: str, what: str) -> Damaged:
        return Damaged(f"{self.where}: {column} is {_short(self.row[column])}, not {what}")

    def _json(self, column: str, what: str) -> Any:
        text = self.row[column]
        try:
            return json.loads(text)
        except (TypeError, ValueError):
            raise self._bad(column, what) from None

    def floats(self, column: str, n: int | None = None) -> np.ndarray:
        """A JSON list of finite numbers (``n`` of them when given), or ``n`` packed (:func:`pack_grid`)."""
        what = f"a list of {n} finite numbers" if n is not None else "a list of finite numbers"
        data = self.row[column]
        if isinstance(data, bytes):
            if n is None or len(data) != 8 * n:
                raise self._bad(column, what)
            x = list(_packer(n).unpack(data))
        else:
            x = self._json(column, what)
        if not _numbers(x, n):
            raise self._bad(column, what)
        return np.array(x, dtype=float)

    def grid(self, column: str, rows: int, columns: int) -> list[list[float]]:
        """``rows`` lists of ``columns`` finite numbers: packed (:func:`pack_grid`), or as JSON text
        (knowledge bases of version 2)."""
        what = f"{rows} lists of {columns} finite numbers"
        data = self.row[column]
        if isinstance(data, bytes):
            if len(data) != 8 * rows * columns:
                raise self._bad(column, what)
            flat = _packer(rows * columns).unpack(data)
            x = [list(flat[r * columns : (r + 1) * columns]) for r in range(rows)]
        else:
            x = self._json(column, what)
        if not _grid(x, rows, columns):
            raise self._bad(column, what)
        return x

    def ints(self, column: str) -> tuple[int, ...]:
        """A JSON list of integers."""
        x = self._json(column, "a list of integers")
        if not (isinstance(x, list) and all(isinstance(i, int) and not isinstance(i, bool) for i in x)):
            raise self._bad(column, "a list of integers")
        return tuple(x)

    def count(self, column: str) -> int:
        """An integer from 0 on."""
        if not _count(self.row[column]):
            raise self._bad(column, "an integer from 0 on")
        return self.row[column]

    def number(self, column: str) -> float:
        """A finite number."""
        if not _number(self.row[column]):
            raise self._bad(column, "a finite number")
        return float(self.row[column])

    def flag(self, column: str) -> bool:
        """0 or 1."""
        if self.row[column] not in (0, 1) or isinstance(self.row[column], float):
            raise self._bad(column, "0 or 1")
        return bool(self.row[column])

    def trial(self, column: str, percept_size: int, action_size: int) -> tuple | None:
        """``[percept, context, command levels, random]`` (None: an episode's restart): a step kept for
        a new level to replay."""
        text = self.row[column]
        if text is None:
            return None
        what = f"[percept, context, command levels, random] of {percept_size} and {action_size} channels"
        if isinstance(text, bytes):  # packed (:func:`pack_trial`)
            packer = _trial_packer(percept_size, action_size)
            if len(text) != packer.size:
                raise self._bad(column, what)
            flat, n = packer.unpack(text), 2 * percept_size
            x = [list(flat[:percept_size]), list(flat[percept_size:n]), list(flat[n : n + action_size])]
            x.append([int(b) for b in flat[n + action_size :]])
        else:
            x = self._json(column, what)
        if not (
            isinstance(x, list)
            and len(x) == 4
            and _numbers(x[0], percept_size)
            and _numbers(x[1], percept_size)
            and _ints(x[2], action_size)
            and _ints(x[3], action_size)
        ):
            raise self._bad(column, what)
        return np.array(x[0], dtype=float), np.array(x[1], dtype=float), x[2], np.array(x[3], dtype=bool)

    def features(self, column: str, percept_size: int) -> tuple[Feature, ...]:
        """``["channel:1", "product:0,2"]``: features of the percept's channels."""
        what = f"a list of features of channels 0..{percept_size - 1}"
        items = self._json(column, what)
        if not isinstance(items, list):
            raise self._bad(column, what)
        out = []
        for item in items:
            kind, _, chans = item.partition(":") if isinstance(item, str) else ("", "", "")
            try:
                channels = tuple(int(c) for c in chans.split(","))
            except ValueError:
                raise self._bad(column, what) from None
            if _ARITY.get(kind) != len(channels) or not all(0 <= c < percept_size for c in channels):
                raise self._bad(column, what)
            out.append(Feature(kind, channels))
        return tuple(out)
