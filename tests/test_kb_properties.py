"""Property-based tests of damaged knowledge bases (docs/reliability.md): the ``kb.sqlite`` of a short
run (two levels, a plan, a goal link, events), damaged, given to ``astrobaby kb show`` and to
``astrobaby run --resume DIR`` (3 steps, into another folder and into DIR itself) in this process.
Whatever the file: exit code 0, or 2 with one line on stderr; never a traceback; and the damaged
file left as it was -- byte for byte, by ``kb show``, by a resume into another folder, and by a
resume in place that is refused before its first step.

The damage: the file cut short; bytes overwritten at random offsets, or a page zeroed; random
bytes, text, an empty file, another SQLite database; and through SQLite -- a table dropped or
renamed, a column dropped or renamed, a meta record deleted or its value replaced (wrong format,
version, type, size), a column of some rows replaced by garbled JSON, NULL, text, huge numbers or
bytes that are not UTF-8.
"""

import collections
import json
import math
import re
import shutil
import sqlite3
import struct
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from policies import with_learner
from properties import SETTINGS, cli, examples

ROOT = Path(__file__).resolve().parent.parent
TABLES = ["meta", "levels", "goal_links", "schemata", "typical", "events"]


@pytest.fixture(scope="module")
def earlier(tmp_path_factory) -> dict:
    """A run of beacon_planar.yaml that generalized once (1200 steps): its scenario, its KB's bytes, its
    tables and columns and meta keys."""
    folder = tmp_path_factory.mktemp("kb_properties")
    scenario = folder / "bp.yaml"
    scenario.write_text(
        with_learner((ROOT / "scenarios" / "beacon_planar.yaml").read_text(), "generalization: {min_schemata: 300}")
    )
    run = folder / "earlier"
    assert cli(["run", str(scenario), "-o", str(run), "--steps", "1200", "--no-progress"], seconds=30)[0] == 0
    kb = run / "kb.sqlite"
    with sqlite3.connect(f"file:{kb}?immutable=1", uri=True) as db:
        columns = {t: [c for (_, c, *_) in db.execute(f"PRAGMA table_info({t})")] for t in TABLES}
        keys = [k for (k,) in db.execute("SELECT key FROM meta ORDER BY key")]
        assert db.execute("SELECT COUNT(*) FROM levels").fetchone()[0] == 2
    return {"scenario": scenario, "folder": folder, "kb": kb.read_bytes(), "columns": columns, "keys": keys}


# fmt: off
GARBLED = [
    "[", "]", "x", "", "null", "[]", "{}", "[null]", "[[1]]", "[1,", '"a"', "-1", "1e999", "[1e999]", "[NaN]",
    '["channel:9"]', '["bogus:0"]', '["channel:x"]', '["channel:0,1"]', '{"1": 2}', "[true, false]", "[0.5, 0.5, 0.5]",
    None, 3.5, -7, 2**63 - 1, b"\xff\xfe", "\x00",
    # packed grids (typical and explored statistics): cut short, of another size, not finite
    b"\x00" * 8, b"\x00" * 79, struct.pack("<10d", *[math.nan] * 10), struct.pack("<10d", *[math.inf] * 10),
    struct.pack("<15d", *range(15)), struct.pack("<10d", *[1.0] * 9, math.nan),
]
META = [
    "null", '"x"', "-1", "0", "1e999", "[1, 2]", "{}", '{"1": "x"}', "not json", "true", "[[1]]", "99999999999999999999",
    '"2"', "2", "3", '"astrobaby-kb"', '{"1": [true]}', '{"1": null}', '{"1": [[0.0]]}', "[0.1, 0.2, 0.3]", "[1e999, 1, 1]",
]
# fmt: on


@st.composite
def damage(draw, earlier: dict) -> tuple:
    """A recipe: ``("bytes", raw)`` for a file of these bytes, ``("sql", statements)`` to run on the KB."""
    raw = earlier["kb"]
    kind = draw(st.sampled_from(["cut", "overwritten", "other file", "sql", "sql", "sql"]))
    if kind == "cut":
        return kind, ("bytes", raw[: draw(st.integers(0, len(raw) - 1))])
    if kind == "overwritten":
        out = bytearray(raw)
        if draw(st.booleans()):
            page = draw(st.integers(0, len(raw) // 4096 - 1))
            out[page * 4096 : (page + 1) * 4096] = bytes(4096)
        for _ in range(draw(st.integers(0, 20))):
            k = draw(st.integers(0, len(out) - 1))
            chunk = draw(st.binary(min_size=1, max_size=16))
            out[k : k + len(chunk)] = chunk
        return kind, ("bytes", bytes(out[: len(raw)]))
    if kind == "other file":
        other = draw(st.sampled_from(["random", "text", "empty", "sqlite"]))
        if other == "sqlite":
            return f"{kind}: sqlite", ("sql", ["CREATE TABLE meta (key TEXT, value TEXT)"], True)
        data = {"random": draw(st.binary(max_size=5000)), "text": b"format: astrobaby-kb\n", "empty": b""}[other]
        return f"{kind}: {other}", ("bytes", data)
    return draw(statements(earlier))


@st.composite
def statements(draw, earlier: dict) -> tuple:
    """One to three changes through SQLite."""
    out, names = [], []
    for _ in range(draw(st.integers(1, 3))):
        table = draw(st.sampled_from(TABLES))
        column = draw(st.sampled_from(earlier["columns"][table]))
        op = draw(
            st.sampled_from(
                [
                    "drop",
                    "rename",
                    "drop column",
                    "rename column",
                    "meta",
                    "meta",
                    "delete meta",
                    "rows",
                    "rows",
                    "rows",
                ]
            )
        )
        names.append(op)
        if op == "drop":
            out.append(f"DROP TABLE IF EXISTS {table}")
        elif op == "rename":
            out.append(f"ALTER TABLE {table} RENAME TO old_{table}")
        elif op == "drop column":
            out.append(f"ALTER TABLE {table} DROP COLUMN {column}")
        elif op == "rename column":
            out.append(f"ALTER TABLE {table} RENAME COLUMN {column} TO x_{column}")
        elif op in ("meta", "delete meta"):
            key = draw(st.sampled_from(earlier["keys"]))
            value = draw(st.sampled_from(META))
            out.append(
                ("DELETE FROM meta WHERE key=?", (key,))
                if op == "delete meta"
                else ("UPDATE meta SET value=? WHERE key=?", (value, key))
            )
        else:
            table = draw(st.sampled_from(["levels", "schemata", "typical", "events", "goal_links"]))
            column = draw(st.sampled_from(earlier["columns"][table]))
            value = draw(st.sampled_from(GARBLED))
            limit = draw(st.sampled_from([1, 5, 10_000]))
            out.append(
                (
                    f"UPDATE OR IGNORE {table} SET {column}=? WHERE rowid IN (SELECT rowid FROM {table} ORDER BY random() LIMIT ?)",
                    (value, limit),
                )
            )
    return f"sql: {', '.join(names)}", ("sql", out, False)


def make(path: Path, earlier: dict, recipe: tuple) -> None:
    """The damaged KB at ``path``: one file, in WAL mode as every knowledge base (SQLite removes the WAL
    when it closes)."""
    if recipe[0] == "bytes":
        path.write_bytes(recipe[1])
        return
    _, todo, blank = recipe
    if not blank:
        path.write_bytes(earlier["kb"])
    db = sqlite3.connect(path)
    try:
        for statement in todo:
            sql, args = (statement, ()) if isinstance(statement, str) else statement
            try:
                db.execute(sql, args)
            except sqlite3.Error:  # a statement the damage before it made impossible (a column of a dropped table)
                pass
        db.commit()
    finally:
        db.close()


def test_the_unbroken_kb_resumes_and_shows(earlier, tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    (run / "kb.sqlite").write_bytes(earlier["kb"])
    assert cli(["kb", "show", str(run / "kb.sqlite")])[0] == 0
    args = ["run", str(earlier["scenario"]), "--resume", str(run), "--steps", "3", "--no-progress"]
    # a whole run (the robot built, the KB restored): its time is not what this test is about, and 3 s
    # failed once with four CPU-heavy jobs on the two cores; a refused file is still timed at 3 s
    assert cli(args + ["-o", str(tmp_path / "out")], seconds=20)[0] == 0
    assert (run / "kb.sqlite").read_bytes() == earlier["kb"]
    assert cli(args + ["-o", str(run)], seconds=20)[0] == 0


def test_a_kb_before_its_calibration_resumes(earlier, tmp_path):
    """After one step the learner has its creator's level and no quanta yet (null): whole, not damaged."""
    run = tmp_path / "run"
    assert cli(["run", str(earlier["scenario"]), "-o", str(run), "--steps", "1", "--no-progress"])[0] == 0
    args = ["run", str(earlier["scenario"]), "--resume", str(run), "-o", str(tmp_path / "out"), "--steps", "3"]
    assert cli(args + ["--no-progress"])[0] == 0


def test_kb_show_of_a_damaged_kb_gives_ok_or_one_line(earlier, tmp_path):
    counts: collections.Counter = collections.Counter()

    @settings(SETTINGS, max_examples=examples(200))
    @given(damage(earlier))
    def check(example):
        kind, recipe = example
        kb = tmp_path / "kb.sqlite"
        make(kb, earlier, recipe)
        before = kb.read_bytes()
        code, _, err = cli(["kb", "show", str(kb), "--dot", str(tmp_path / "kb.dot")])
        assert kb.read_bytes() == before
        assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith("kb.sqlite")) == ["kb.sqlite"]
        counts[f"{kind.split(': ')[0]}: {'shown' if code == 0 else 'refused'}"] += 1

    check()
    print(f"kb show: {sum(counts.values())} examples, {sorted(counts.items())}")


def test_resuming_from_a_damaged_kb_gives_ok_or_one_line_and_leaves_it(earlier, tmp_path):
    """Into another folder: the damaged file is only read.  In place: refused before the first step,
    nothing is written into it; a resume that ran wrote its knowledge, as any run does."""
    counts: collections.Counter = collections.Counter()
    errors: collections.Counter = collections.Counter()

    @settings(SETTINGS, max_examples=examples(30))
    @given(damage(earlier))
    def check(example):
        kind, recipe = example
        src = tmp_path / "src"
        shutil.rmtree(src, ignore_errors=True)
        src.mkdir()
        make(src / "kb.sqlite", earlier, recipe)
        before = (src / "kb.sqlite").read_bytes()
        args = ["run", str(earlier["scenario"]), "--resume", str(src), "--steps", "3", "--no-progress"]
        code, _, err = cli(args + ["-o", str(tmp_path / "out"), "--overwrite"], seconds=10)
        assert (src / "kb.sqlite").read_bytes() == before
        assert sorted(p.name for p in src.iterdir()) == ["kb.sqlite"]
        in_place, _, _ = cli(args + ["-o", str(src)], seconds=10)
        summary = src / "summary.json"
        if in_place == 2 and (not summary.is_file() or json.loads(summary.read_text())["steps"] == 0):
            assert (src / "kb.sqlite").read_bytes() == before
        assert code == in_place, (code, in_place)
        counts[f"{kind.split(': ')[0]}: {'resumed' if code == 0 else 'refused'}"] += 1
        if code:
            errors[re.sub(r"\d+", "#", err.split(": ", 2)[-1].replace(str(tmp_path), ""))[:80]] += 1

    check()
    print(f"resume: {sum(counts.values())} examples, {sorted(counts.items())}")
    print(f"their errors: {errors.most_common(10)}")


def test_a_resume_in_place_that_is_refused_writes_nothing(earlier, tmp_path):
    """A KB whose schema rows are garbled: refused at restore, in one line, and left as it was (before,
    the learner's final snapshot wrote the knowledge it had not restored over it)."""
    src = tmp_path / "src"
    src.mkdir()
    make(src / "kb.sqlite", earlier, ("sql", [("UPDATE schemata SET action='[1,'", ())], False))
    before = (src / "kb.sqlite").read_bytes()
    args = ["run", str(earlier["scenario"]), "--resume", str(src), "-o", str(src), "--steps", "3", "--no-progress"]
    code, _, err = cli(args)
    assert code == 2 and "kb.sqlite: damaged (schemata 1: action is " in err, err
    assert (src / "kb.sqlite").read_bytes() == before


def test_a_kb_of_an_earlier_version_resumes_as_the_same_kb_of_version_5(tmp_path):
    """Version 2 kept the experience statistics as JSON text, 3 packs them, 4 adds the squares of the
    random signal's statistics, 5 packs a schema's mean percept and context and the recent trials.  A
    knowledge base without random-signal statistics (``attention.explored`` off) in any of the four
    resumes into byte-identical episodes, and an earlier one, resumed in place, becomes version 5 with
    the new column (its old rows still read)."""
    scenario = tmp_path / "bp.yaml"
    scenario.write_text(
        with_learner(
            (ROOT / "scenarios" / "beacon_planar.yaml").read_text(),
            "generalization: {min_schemata: 300}",
            "attention: {explored: false}",
        )
    )
    first = tmp_path / "first"
    assert cli(["run", str(scenario), "-o", str(first), "--steps", "1200", "--no-progress"], seconds=30)[0] == 0
    runs = {}
    for version in ("5", "4", "3", "2"):
        src = tmp_path / f"v{version}"
        src.mkdir()
        (src / "kb.sqlite").write_bytes((first / "kb.sqlite").read_bytes())
        with sqlite3.connect(src / "kb.sqlite") as db:
            assert db.execute("SELECT COUNT(*) FROM explored").fetchone()[0] == 0
            if version != "5":  # a schema's numbers as text
                rows = db.execute("SELECT id, percept, context FROM schemata").fetchall()
                assert rows and all(isinstance(r[1], bytes) for r in rows)
                text = [(as_list(x), as_list(k), i) for i, x, k in rows]
                db.executemany("UPDATE schemata SET percept=?, context=? WHERE id=?", text)
            if version in ("3", "2"):
                db.execute("ALTER TABLE explored DROP COLUMN sq")
            if version == "2":
                rows = db.execute("SELECT level, key, n, total FROM typical").fetchall()
                assert rows and all(isinstance(r[2], bytes) for r in rows)
                text = [(as_text(n), as_text(t), level, k) for level, k, n, t in rows]
                db.executemany("UPDATE typical SET n=?, total=? WHERE level=? AND key=?", text)
            db.execute("UPDATE meta SET value=? WHERE key='version'", (version,))
        args = ["run", str(scenario), "--resume", str(src), "--steps", "1500", "--no-progress"]
        assert cli(args + ["-o", str(tmp_path / f"out{version}")], seconds=30)[0] == 0
        runs[version] = (tmp_path / f"out{version}" / "episodes.csv").read_bytes()
        assert cli(args + ["-o", str(src)], seconds=30)[0] == 0
        with sqlite3.connect(f"file:{src / 'kb.sqlite'}?immutable=1", uri=True) as db:
            assert db.execute("SELECT value FROM meta WHERE key='version'").fetchone()[0] == "5"
            assert "sq" in [c for (_, c, *_) in db.execute("PRAGMA table_info(explored)")]
    assert runs["2"] == runs["5"] and runs["3"] == runs["5"] and runs["4"] == runs["5"] and runs["5"].count(b"\n") > 2


def test_the_trials_of_an_earlier_version_read_as_the_packed_ones():
    """A remembered step kept as version 4's JSON text and as version 5's packed bytes reads back the same;
    a packed one of the wrong size, or with a number not finite, is refused as damaged."""
    from astrobaby.controller.records import Damaged, Record, pack_trial

    trial = (
        np.array([0.25, -1e-9, 3.0]),
        np.array([1.5, 2.0, -7.125]),
        [0, 4, 2, 6],
        np.array([True, False, False, True]),
    )
    text = json.dumps([trial[0].tolist(), trial[1].tolist(), trial[2], trial[3].astype(int).tolist()])
    read = [Record("trials", {"seq": 1, "trial": v}).trial("trial", 3, 4) for v in (text, pack_trial(trial))]
    for a, b in zip(*read):
        assert np.array_equal(a, b) and type(a) is type(b)
    assert np.array_equal(read[1][0], trial[0]) and read[1][2] == trial[2]
    nan = (np.array([0.25, math.nan, 3.0]), *trial[1:])
    for bad in (pack_trial(trial)[:-1], pack_trial(nan)):
        with pytest.raises(Damaged, match="trials 1: trial is"):
            Record("trials", {"seq": 1, "trial": bad}).trial("trial", 3, 4)


def test_a_kb_of_version_3_with_random_signal_statistics_is_shown_not_resumed(earlier, tmp_path):
    """Version 3 kept the random signal's statistics without their squares, whose variance the
    attention's relevance reads since version 4: such a knowledge base is refused for a resume in one
    line that names the file given, exit code 2, its file untouched, no copy of it left in another
    output folder, and ``kb show`` still reads it."""
    run = tmp_path / "run"
    run.mkdir()
    kb = run / "kb.sqlite"
    kb.write_bytes(earlier["kb"])
    with sqlite3.connect(kb) as db:
        assert db.execute("SELECT COUNT(*) FROM explored").fetchone()[0] > 0
        db.execute("ALTER TABLE explored DROP COLUMN sq")
        db.execute("UPDATE meta SET value='3' WHERE key='version'")
    before = kb.read_bytes()
    args = ["run", str(earlier["scenario"]), "--resume", str(run), "--steps", "1500", "--no-progress"]
    for out in (tmp_path / "out", run):
        code, _, err = cli(args + ["-o", str(out)], seconds=30)
        assert code == 2 and "version 3 keeps no squares of the random signal" in err and "not resumed" in err, err
        assert f"knowledge base {kb}:" in err and len(err.strip().splitlines()) == 1, err
        assert kb.read_bytes() == before
    assert not list((tmp_path / "out").glob("kb.sqlite*"))
    code, shown, _ = cli(["kb", "show", str(kb)], seconds=30)
    assert code == 0 and "level 2" in shown
    # the refused run never stepped: a run from scratch takes its folder without --overwrite
    code, _, err = cli(["run", str(earlier["scenario"]), "--steps", "20", "--no-progress", "-o", str(tmp_path / "out")])
    assert code == 0, err
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["status"] == "ok"


def as_list(packed: bytes) -> str:
    """A packed vector as version 4's JSON text."""
    return json.dumps(list(struct.unpack(f"<{len(packed) // 8}d", packed)))


def as_text(packed: bytes) -> str:
    """A packed grid of the test's KB (channels by command levels) as version 2's JSON text."""
    flat = struct.unpack(f"<{len(packed) // 8}d", packed)
    levels = 5
    return json.dumps([list(flat[i : i + levels]) for i in range(0, len(flat), levels)])


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("goal_ahead", '"yes"'),
        ("excluded", '{"1": [true]}'),
        ("progress", '{"1": "x"}'),
        ("progress", '{"1": {"record": "x", "steps": 0, "met": 0, "shares": null}}'),
        ("progress", '{"1": {"record": [0.5], "steps": -1, "met": 0, "shares": null}}'),
        ("progress", '{"1": {"record": [], "steps": 0, "met": 0, "shares": [1.0]}}'),
        ("within", '{"1": "2"}'),
        ("within", '{"1": 99}'),  # a level that is not there
        ("within", '{"1": 1}'),  # its own band
        ("bangbang", '{"1": [3]}'),
        ("bangbang", '{"1": [3, -1]}'),
    ],
)
def test_a_damaged_record_of_the_later_mechanisms_is_refused_in_one_line(earlier, tmp_path, key, value):
    """The records the re-evaluation and the creator's goal watch keep (absent from older knowledge
    bases, so optional) are checked as the others: one line naming the record, exit 2."""
    src = tmp_path / "src"
    src.mkdir()
    make(src / "kb.sqlite", earlier, ("sql", [("INSERT OR REPLACE INTO meta VALUES (?, ?)", (key, value))], False))
    args = ["run", str(earlier["scenario"]), "--resume", str(src), "-o", str(tmp_path / "out"), "--steps", "3"]
    code, _, err = cli(args + ["--no-progress"])
    assert code == 2 and f"damaged (meta {key} is " in err, err
