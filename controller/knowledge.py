"""The knowledge base: the semantic network in SQLite.

Sec. II-B(1): "The storage of schema is done based upon a concept called
semantic network" (Fig. 1) -- here: levels of resolution with their goals, the
goal links between them (which level's sub-goal a finer level pursues), the
schemata with their statistics, the experience statistics the typical actions
are drawn from (per finest situation cell), and the events by which the network grew
(level created, feature found, goal passed, goal judged ahead, schema promoted, schema killed),
each with the step at which it happened.

WAL journal mode; the learner commits when the master keeps its run record with
the knowledge (at an episode's end, every ``checkpoint_every`` steps of the
scenario), at every episode's end when no master keeps one (the learner exported
as an FMU, in another tool's master), and when it terminates, so a run that stops
on an error keeps what it had learned.  Closing checkpoints the WAL into the file,
and a reader of a closed knowledge base leaves no ``-wal`` or ``-shm`` file beside
it: a finished run's knowledge base is one file.

Levels are numbered from 1 (level 1 pursues the creator's goal), in the
tables, in the events and in their details (``coarse``).
"""

from __future__ import annotations

import json
import os
import sqlite3
from pathlib import Path
from typing import Any

from astrobaby.cosim.errors import ParameterError

__all__ = ["KnowledgeBase", "FORMAT", "VERSION", "check_file", "connect_read_only"]

FORMAT = "astrobaby-kb"
VERSION = 5
#: the versions this astrobaby reads: 2 kept the experience statistics as JSON text, 3 as binary, 4 also
#: the squares of the random signal's Δgoodness (``explored.sq``, the variance the attention's relevance
#: reads), 5 also a schema's mean percept and context and the recent trials packed (float64; a row of an
#: earlier version, as text, still reads).  A knowledge base of an earlier version that a resumed run
#: writes into becomes version 5; one whose random-signal statistics lack the squares is shown and
#: reported, not resumed (:meth:`KnowledgeBase.lacks_squares`).
READS = ("2", "3", "4", "5")

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS levels (
    id INTEGER PRIMARY KEY, position INTEGER NOT NULL, created INTEGER NOT NULL,
    goal TEXT NOT NULL, goal_features TEXT NOT NULL, goal_target TEXT NOT NULL, goal_band TEXT NOT NULL,
    plan TEXT, plan_features TEXT, plan_c TEXT, plan_band TEXT, plan_action TEXT, plan_n INTEGER,
    channels TEXT);
CREATE TABLE IF NOT EXISTS goal_links (
    coarse INTEGER NOT NULL, fine INTEGER NOT NULL, goal TEXT NOT NULL, PRIMARY KEY (coarse, fine));
CREATE TABLE IF NOT EXISTS schemata (
    id INTEGER PRIMARY KEY, level INTEGER NOT NULL, key TEXT NOT NULL, action TEXT NOT NULL,
    percept BLOB NOT NULL, context BLOB NOT NULL, n INTEGER NOT NULL, mean REAL NOT NULL,
    successes INTEGER NOT NULL, promoted INTEGER NOT NULL, killed INTEGER NOT NULL,
    created INTEGER NOT NULL, active INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS typical (
    level INTEGER NOT NULL, key TEXT NOT NULL, n BLOB NOT NULL, total BLOB NOT NULL,
    PRIMARY KEY (level, key));
CREATE TABLE IF NOT EXISTS explored (
    level INTEGER NOT NULL, row INTEGER NOT NULL, cell TEXT NOT NULL, n BLOB NOT NULL, total BLOB NOT NULL,
    count INTEGER NOT NULL, sq BLOB, PRIMARY KEY (level, row));
CREATE TABLE IF NOT EXISTS trials (seq INTEGER PRIMARY KEY, trial BLOB);
CREATE TABLE IF NOT EXISTS events (
    id INTEGER PRIMARY KEY AUTOINCREMENT, step INTEGER NOT NULL, kind TEXT NOT NULL,
    level INTEGER, schema INTEGER, detail TEXT NOT NULL);
"""

EVENT_KINDS = (
    "level created",
    "feature found",
    "goal passed",
    "bang-bang goal passed",
    "goal judged ahead",
    "channel dropped",
    "channels chosen",
    "plan judged",
    "plan dropped",
    "schema promoted",
    "schema killed",
)


def _made_whole(path: Path) -> None:
    """A new, empty knowledge base at ``path`` (its tables and its format): made beside it and renamed into
    place, so that a run killed while it is made leaves no file rather than one without its tables."""
    new = Path(str(path) + ".new")
    new.unlink(missing_ok=True)
    db = sqlite3.connect(new)
    try:
        db.executescript(_SCHEMA)
        db.executemany("INSERT INTO meta VALUES (?, ?)", [("format", FORMAT), ("version", str(VERSION))])
        db.commit()
    finally:
        db.close()
    os.replace(new, path)


class KnowledgeBase:
    """One SQLite file holding a learner's semantic network.

    Parameters
    ----------
    path : Path
    fresh : bool
        Start empty ("all knowledge was deleted from the database (except
        bootstrap)"); otherwise the file must be an astrobaby knowledge base of
        this version.
    read_only : bool
        Open an existing knowledge base for reading only (``kb show``, reports):
        the file is never written, not even its tables created.
    """

    def __init__(self, path: str | Path, fresh: bool, read_only: bool = False):
        self.path = Path(path)
        self.read_only = read_only
        #: the chain of levels, (id, created) of each, at this learner's last snapshot (None: none yet)
        self.chain_saved: tuple[tuple[int, int], ...] | None = None
        self.trials_saved = 0  # the number of the last trial written
        self.trials_of: object | None = None  # ... of these trials (a drop starts new ones)
        #: the learner's step at the last snapshot (None: none yet)
        self.step_saved: int | None = None
        if read_only:
            check_file(self.path)
            self.db = connect_read_only(self.path)
            return
        if fresh:
            for suffix in ("", "-wal", "-shm"):
                Path(str(self.path) + suffix).unlink(missing_ok=True)
            self.path.parent.mkdir(parents=True, exist_ok=True)
            _made_whole(self.path)
        else:
            check_file(self.path)
        # one learner uses it at a time, but an FMU master may call it from several threads (libcosim)
        self.db = sqlite3.connect(self.path, check_same_thread=False)
        self.db.execute("PRAGMA journal_mode=WAL")
        # a commit reaches the WAL file without an fsync each time: a killed process loses nothing
        # committed and the file stays whole; only a power cut can lose the last commits
        self.db.execute("PRAGMA synchronous=NORMAL")
        self.db.executescript(_SCHEMA)
        if "sq" not in _columns(self.db)["explored"]:  # version 2 or 3, with no explored rows
            self.db.execute("ALTER TABLE explored ADD COLUMN sq BLOB")
        self.db.executemany("INSERT OR IGNORE INTO meta VALUES (?, ?)", [("format", FORMAT), ("version", str(VERSION))])
        self.db.execute("UPDATE meta SET value=? WHERE key='version'", (str(VERSION),))  # what it writes now
        self.db.commit()

    # -- writing ------------------------------------------------------------------

    def event(self, step: int, kind: str, level: int | None, schema: int | None, **detail) -> None:
        assert kind in EVENT_KINDS, kind
        self.db.execute(
            "INSERT INTO events (step, kind, level, schema, detail) VALUES (?, ?, ?, ?, ?)",
            (step, kind, level, schema, json.dumps(detail, default=float, ensure_ascii=False)),
        )

    def set_meta(self, **values: Any) -> None:
        self.db.executemany(
            "INSERT OR REPLACE INTO meta VALUES (?, ?)", [(k, json.dumps(v)) for k, v in values.items()]
        )

    def save_levels(self, rows: list[tuple], links: list[tuple]) -> None:
        self.db.execute("DELETE FROM levels")
        self.db.executemany("INSERT INTO levels VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)", rows)
        self.db.execute("DELETE FROM goal_links")
        self.db.executemany("INSERT INTO goal_links VALUES (?, ?, ?)", links)

    def save_schemata(self, rows: list[tuple]) -> None:
        self.db.executemany("INSERT OR REPLACE INTO schemata VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)", rows)

    def forget_levels(self, ids: list[int] | None) -> None:
        """Delete the schemata and experience statistics of the levels ``ids`` (None: of every level)."""
        where, args = ("", ()) if ids is None else (f" WHERE level IN ({', '.join('?' * len(ids))})", tuple(ids))
        for table in ("schemata", "typical", "explored"):
            self.db.execute(f"DELETE FROM {table}{where}", args)

    def mark_active(self, level: int) -> None:
        """The schemata of ``level`` are the active (actuator) level's, the others not."""
        self.db.execute("UPDATE schemata SET active = (level = ?) WHERE active != (level = ?)", (level, level))

    def save_typical(self, rows: list[tuple]) -> None:
        """``(level, key, n, total)`` rows of the typical actions' finest cells, each written over the
        one it had (updated in place: a row moved to the table's end would dirty two pages)."""
        self.db.executemany(
            "INSERT INTO typical VALUES (?, ?, ?, ?) "
            "ON CONFLICT (level, key) DO UPDATE SET n = excluded.n, total = excluded.total",
            rows,
        )

    def save_explored(self, rows: list[tuple]) -> None:
        """``(level, row, cell, n, total, count, sq)`` rows of the random signal's statistics, each
        written over the one it had."""
        self.db.executemany(
            "INSERT INTO explored VALUES (?, ?, ?, ?, ?, ?, ?) ON CONFLICT (level, row) DO UPDATE SET "
            "cell = excluded.cell, n = excluded.n, total = excluded.total, count = excluded.count, sq = excluded.sq",
            rows,
        )

    def save_trials(self, rows: list[tuple[int, str | None]], first: int | None) -> None:
        """``(seq, trial)`` rows of the recent steps; those before ``first`` are dropped (all: None)."""
        self.db.execute("DELETE FROM trials WHERE seq < ?", (first if first is not None else 2**62,))
        self.db.executemany("INSERT OR REPLACE INTO trials VALUES (?, ?)", rows)

    def commit(self) -> None:
        self.db.commit()

    def close(self) -> None:
        """Commit, checkpoint the WAL into the file (a writer), and close."""
        if not self.read_only:
            self.db.commit()
            self.db.execute("PRAGMA wal_checkpoint(TRUNCATE)")
        self.db.close()

    # -- reading ------------------------------------------------------------------

    def meta(self) -> dict[str, Any]:
        out = {}
        for k, v in self.db.execute("SELECT key, value FROM meta"):
            try:
                out[k] = json.loads(v)
            except json.JSONDecodeError:
                out[k] = v
        return out

    def has(self, table: str) -> bool:
        """Whether the file holds ``table`` (one of :data:`LATER_TABLES` may be missing)."""
        return (
            self.db.execute("SELECT 1 FROM sqlite_master WHERE type='table' AND name=?", (table,)).fetchone()
            is not None
        )

    def lacks_squares(self) -> bool:
        """Whether the file holds random-signal statistics without their squares (versions 2 and 3),
        which the attention's relevance reads since version 4 and which cannot be made up afterwards."""
        if not self.has("explored") or "sq" in _columns(self.db)["explored"]:
            return False
        return self.db.execute("SELECT 1 FROM explored LIMIT 1").fetchone() is not None

    def rows(self, table: str, order: str = "id") -> list[sqlite3.Row]:
        self.db.row_factory = sqlite3.Row
        try:
            return list(self.db.execute(f"SELECT * FROM {table} ORDER BY {order}"))
        finally:
            self.db.row_factory = None

    def top_schemata(self, level: int, top: int) -> list[tuple]:
        """The ``top`` living schemata of ``level`` by n x mean Δgoodness:
        ``(id, key, action, n, mean, promoted)`` rows."""
        return self.db.execute(
            "SELECT id, key, action, n, mean, promoted FROM schemata WHERE level=? "
            "AND killed=0 ORDER BY mean * n DESC LIMIT ?",
            (level, top),
        ).fetchall()

    def schema_count(self, level: int) -> tuple[int, int]:
        """``(schemata, killed)`` of ``level``."""
        n, killed = self.db.execute("SELECT COUNT(*), SUM(killed) FROM schemata WHERE level=?", (level,)).fetchone()
        return n, killed or 0

    def typical_cells(self, level: int) -> int:
        """Finest situation cells of ``level`` with experience statistics."""
        return self.db.execute("SELECT COUNT(*) FROM typical WHERE level=?", (level,)).fetchone()[0]

    def event_counts(self) -> dict[str, int]:
        """How many events of each kind."""
        return dict(self.db.execute("SELECT kind, COUNT(*) FROM events GROUP BY kind ORDER BY kind"))

    def event_steps(self, kind: str) -> list[int]:
        """The steps of the events of ``kind``, in order."""
        return [s for (s,) in self.db.execute("SELECT step FROM events WHERE kind=? ORDER BY id", (kind,))]


def connect_read_only(path: Path) -> sqlite3.Connection:
    """A connection that only reads ``path`` and leaves no file beside it.

    A read-only connection to a WAL database creates ``-wal`` and ``-shm`` files
    it cannot remove.  Without a ``-wal`` file no writer has the database open
    (SQLite removes it when the last one closes), so the file is opened as
    immutable (no locks, no side files); with one -- a run going on, or one that
    was killed -- it is read through the WAL, as SQLite must.
    """
    path = Path(path)
    mode = "mode=ro" if Path(f"{path}-wal").exists() else "immutable=1"
    return sqlite3.connect(f"{path.resolve().as_uri()}?{mode}", uri=True)


def check_file(path: Path) -> None:
    """A ParameterError (one line) unless ``path`` is an astrobaby KB of this version, whole.

    Whole: SQLite's ``quick_check`` finds no damage, and every table and column of the format is
    there -- so that a damaged file is refused before anything reads or writes it (a writer would
    otherwise create the missing tables in it).
    """
    if not path.is_file():
        raise ParameterError(f"knowledge base {path}: no such file", ("knowledge_base",))
    try:
        db = connect_read_only(path)
        try:
            damage = [f"SQLite's check: {r}" for (r,) in db.execute("PRAGMA quick_check(3)") if r != "ok"]
            meta = {} if damage else dict(db.execute("SELECT key, value FROM meta"))
            missing = [] if damage else _missing_columns(db)
        finally:
            db.close()
    except sqlite3.DatabaseError:
        raise ParameterError(
            f"knowledge base {path}: not an astrobaby knowledge base (not SQLite or no meta table)", ("knowledge_base",)
        ) from None
    except UnicodeDecodeError:  # text SQLite gives that is not UTF-8
        damage = ["a meta record or a table's definition is not UTF-8 text"]
    if damage:
        raise ParameterError(
            f"knowledge base {path}: damaged ({' '.join('; '.join(damage).split())})",
            ("knowledge_base",),
        )
    if meta.get("format") != FORMAT:
        raise ParameterError(f"knowledge base {path}: not an astrobaby knowledge base", ("knowledge_base",))
    if meta.get("version") not in READS:
        raise ParameterError(
            f"knowledge base {path}: version {meta.get('version')} is not supported "
            f"(this astrobaby reads versions {', '.join(READS[:-1])} and {READS[-1]})",
            ("knowledge_base",),
        )
    if missing:
        raise ParameterError(f"knowledge base {path}: damaged ({', '.join(missing)} missing)", ("knowledge_base",))


def _columns(db: sqlite3.Connection) -> dict[str, list[str]]:
    tables = [t for (t,) in db.execute("SELECT name FROM sqlite_master WHERE type='table' ORDER BY rowid")]
    return {t: [c for (_, c, *_) in db.execute(f"PRAGMA table_info('{t}')")] for t in tables if t != "sqlite_sequence"}


def _format_columns() -> dict[str, list[str]]:
    """The tables of the format and their columns, as :data:`_SCHEMA` makes them."""
    db = sqlite3.connect(":memory:")
    try:
        db.executescript(_SCHEMA)
        return _columns(db)
    finally:
        db.close()


_FORMAT_COLUMNS = _format_columns()


#: tables a knowledge base made before they were kept lacks (a writer adds them; readers take none)
LATER_TABLES = ("explored", "trials")
#: columns a knowledge base of an earlier version lacks (a writer adds them)
LATER_COLUMNS = ("explored.sq",)


def _missing_columns(db: sqlite3.Connection) -> list[str]:
    """The tables (``table events``) and columns (``column schemata.key``) of the format that ``db`` lacks."""
    have = _columns(db)
    out = []
    for table, columns in _FORMAT_COLUMNS.items():
        if table not in have and table in LATER_TABLES:
            continue
        if table not in have:
            out.append(f"table {table}")
        else:
            out += [
                f"column {table}.{c}" for c in columns if c not in have[table] and f"{table}.{c}" not in LATER_COLUMNS
            ]
    return out
