"""The knowledge base files of a learner: which one it opens, the copy of an earlier run's, and the
master's run record kept in it.

A run that resumes an earlier one (``resume``: the earlier run's folder) copies its knowledge base
into its own folder first (:func:`take_knowledge`) and continues from it (:func:`read_knowledge`,
through a read-only connection: a damaged file is refused before anything is written into it).
"""

from __future__ import annotations

import os
import sqlite3
from collections.abc import Callable
from pathlib import Path

import numpy as np

from astrobaby.cosim.errors import AstrobabyError, ParameterError

from .knowledge import KnowledgeBase, connect_read_only
from .levels import Level
from .records import Damaged
from .store import Knowledge, restore, snapshot

__all__ = ["RunRecords", "open_knowledge", "read_knowledge", "take_knowledge", "kept_run_state"]


def open_knowledge(p) -> KnowledgeBase | None:
    """The knowledge base of a learner with parameters ``p`` in its run's folder (None: no folder);
    made afresh unless the learner resumes an earlier run or is frozen."""
    if p.run_dir is None:
        return None
    return KnowledgeBase(Path(p.run_dir) / p.knowledge_base, fresh=p.resume is None and not p.frozen)


def read_knowledge(p, grid: np.ndarray, make_level: Callable[..., Level]) -> Knowledge | None:
    """The knowledge in the knowledge base of a learner with parameters ``p`` that resumes or is frozen
    (see :func:`restore`), read through a read-only connection: a damaged one is a ParameterError
    naming it, and nothing has been written into it.

    A refused copy (:func:`take_knowledge`: a run resumed into another folder) is removed, and the
    error names the earlier run's file, the one the user gave."""
    path = Path(p.run_dir) / p.knowledge_base
    source = None if p.resume is None else Path(p.resume) / p.knowledge_base
    copied = source is not None and source.resolve() != path.resolve()
    kb = None
    try:
        try:
            kb = KnowledgeBase(path, fresh=False, read_only=True)
            return restore(kb, p, grid, make_level)
        except AstrobabyError:
            raise
        except Exception as exc:
            what = " ".join((str(exc) if isinstance(exc, Damaged) else f"{type(exc).__name__}: {exc}").split())
            raise ParameterError(f"knowledge base {path}: damaged ({what})") from exc
    except ParameterError as exc:
        if not copied:
            raise
        if kb is not None:
            kb.close()
            kb = None
        path.unlink(missing_ok=True)  # the refused copy goes; the earlier run's file is as it was
        raise ParameterError(exc.message.replace(str(path), str(source)), exc.path) from exc
    finally:
        if kb is not None:
            kb.close()


def take_knowledge(earlier: str | Path, run_dir: str | Path | None, name: str) -> None:
    """Copy the knowledge base ``earlier/name`` into ``run_dir`` (a SQLite backup, so that a live
    WAL is included); nothing to copy when ``run_dir`` is ``earlier`` itself.

    Raises :class:`ParameterError` (path ``("resume",)``) when there is no such file, when it
    is not SQLite, or when there is no ``run_dir`` to continue in.
    """
    earlier, run_dir = Path(earlier), None if run_dir is None else Path(run_dir)
    src = earlier / name
    if not src.is_file():
        raise ParameterError(f"no {name} there", ("resume",))
    if run_dir is None:
        raise ParameterError(f"a learner with no run_dir cannot continue from {src}", ("resume",))
    if earlier.resolve() == run_dir.resolve():
        return  # resumed into its own folder: it continues in place
    dest = run_dir / name
    run_dir.mkdir(parents=True, exist_ok=True)
    copy = Path(str(dest) + ".new")  # renamed into place once whole: a kill mid-copy leaves no kb.sqlite
    copy.unlink(missing_ok=True)
    a, b = connect_read_only(src), sqlite3.connect(copy)  # the earlier run's file is only read
    try:
        a.backup(b)
    except sqlite3.DatabaseError as exc:
        b.close()
        copy.unlink(missing_ok=True)
        raise ParameterError(f"{src} is not an astrobaby knowledge base ({exc})", ("resume",)) from None
    finally:
        a.close()
        b.close()
    for suffix in ("-wal", "-shm"):  # of an earlier file of that name, which the copy replaces
        Path(str(dest) + suffix).unlink(missing_ok=True)
    os.replace(copy, dest)


def kept_run_state(p) -> dict | None:
    """The master's run record kept (:func:`snapshot`) in the knowledge base a learner with
    parameters ``p`` resumes from, or None: not resuming, none kept (made before records were),
    or not a knowledge base (the learner says so when it opens it)."""
    if p.resume is None or p.run_dir is None:
        return None
    try:
        kb = KnowledgeBase(Path(p.run_dir) / p.knowledge_base, fresh=False, read_only=True)
    except ParameterError:
        return None
    try:
        return kb.meta().get("run_state")
    except sqlite3.DatabaseError:
        return None
    finally:
        kb.close()


class RunRecords:
    """The master's run record kept with a learner's knowledge (see :mod:`astrobaby.cosim.slave`,
    "Continuing a run"), for a learner with ``kb``, ``p`` and ``knowledge()``: it keeps the record
    in the commit that saves its knowledge, and gives back the one its knowledge base resumed from.

    Once a master keeps a record, the knowledge is saved with its records only (``kept_by_master``):
    a commit of its own at an episode's end would put knowledge beside a record of another step."""

    #: a master has kept a record with this learner's knowledge: the learner commits no more on its own
    #: at an episode's end (it still does when it terminates)
    kept_by_master = False

    def keep_run_state(self, record) -> None:
        self.kept_by_master = True
        snapshot(self.kb, self.knowledge(), self.p, dict(record))

    def kept_run_state(self) -> dict | None:
        return kept_run_state(self.p)
