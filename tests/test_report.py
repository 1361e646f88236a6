"""analysis/report.py: `astrobaby report DIR` writes one self-contained HTML page (figures as data URIs,
text escaped, analysis.json rendered generically); bad folders are one line and exit 2; headless Chromium
loads every figure."""

import base64
import json
import os
import re
import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest
from test_figures import THREE, tiny_scenario

from astrobaby.controller.knowledge import FORMAT, VERSION
from astrobaby.cosim.cli import main

CHROMIUM = Path("/usr/bin/chromium")
PNG = re.compile(r'<img src="data:image/png;base64,([A-Za-z0-9+/=]+)"')


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """A small learner run with episodes and figures, and a hand-written analysis.json."""
    tmp = tmp_path_factory.mktemp("report")
    out = tmp / "run"
    assert main(["run", str(tiny_scenario(tmp)), "-o", str(out), "--no-progress"]) == 0
    shutil.copy(out / "figures" / "learning_curve.png", out / "figures" / "phase_plane.png")
    analysis = {
        "run": str(out),
        "sections": [
            {
                "id": "stages",
                "title": "Stages <found>",
                "text": "First paragraph.\n\n<script>alert(1)</script> & more",
                "table": {"null-angle goal": 1200, "bang-bang": None, "ratio": 0.123456},
            },
            {
                "id": "baselines",
                "title": "Baselines",
                "text": "Side by side.",
                "table": [{"law": "learner", "steps": 93.5}, {"law": "LQR", "steps": 41, "note": "a < b"}],
                "figures": ["figures/phase_plane.png"],
            },
        ],
    }
    (out / "analysis.json").write_text(json.dumps(analysis))
    return out


def report(run: Path, capsys) -> str:
    assert main(["report", str(run)]) == 0
    assert capsys.readouterr().out.strip() == f"report -> {run / 'report.html'}"
    return (run / "report.html").read_text(encoding="utf-8")


def test_the_report_embeds_every_figure_and_needs_nothing_else(tiny_run, capsys):
    page = report(tiny_run, capsys)
    embedded = [base64.b64decode(m) for m in PNG.findall(page)]
    on_disk = [p.read_bytes() for p in sorted((tiny_run / "figures").glob("*.png"))]
    assert len(on_disk) == 4 and sorted(embedded) == sorted(on_disk)  # each figure exactly once
    assert page.count("<img ") == 4
    assert not re.search(r"(src|href)\s*=\s*[\"']?(https?:|//|file:)", page)
    assert "<link" not in page and "@import" not in page and "url(" not in page
    assert "<script" not in page  # the report has none of its own


def test_the_report_says_what_ran_and_what_was_learned(tiny_run, capsys):
    page = report(tiny_run, capsys)
    summary = json.loads((tiny_run / "summary.json").read_text())
    assert "<h1>astrobaby run: paper_plane_case3</h1>" in page
    for label, value in [("seed", "1"), ("steps", "400"), ("episodes", str(summary["episodes"]))]:
        assert re.search(rf"<th>{label}</th><td[^>]*>{value}</td>", page), label
    assert f"<td>{summary['versions']['exudyn']}</td>" in page
    assert "Knowledge base <code>kb.sqlite</code>" in page and "minimize |goal - 0|" in page
    assert "Top schemata of level" in page
    assert re.search(r"<td>episodes 1-\d+</td>", page) and "<td>all</td>" in page


def test_the_report_numbers_levels_as_the_knowledge_base_does(tiny_run, capsys):
    """One numbering, from 1: the levels table, the goal links (the goals passed: both sub-goals of the
    tiny run come from level 1's plan) and the level of each event."""
    page = report(tiny_run, capsys)
    num = r'<td class="num">(\d+)</td>'
    levels = {int(i) for i in re.findall(rf"<tr>{num}<td>(?:minimize|make) ", page)}
    assert min(levels) == 1 and levels == set(range(1, len(levels) + 1))
    links = {(int(a), int(b)) for a, b in re.findall(rf"<tr>{num}{num}<td>make ", page)}
    assert links == {(1, 2), (1, 3)}
    found = {int(i) for i in re.findall(rf"<td>feature found</td>{num}", page)}
    passed = {int(i) for i in re.findall(rf"<td>goal passed</td>{num}", page)}
    assert found == {1} and passed == {2, 3}


def test_analysis_sections_are_rendered_and_escaped(tiny_run, capsys):
    page = report(tiny_run, capsys)
    assert '<h3 id="stages">Stages &lt;found&gt;</h3>' in page
    assert "<p>&lt;script&gt;alert(1)&lt;/script&gt; &amp; more</p>" in page
    assert '<th>null-angle goal</th><td class="num">1200</td>' in page
    assert "<th>bang-bang</th><td>-</td>" in page and '<td class="num">0.1235</td>' in page
    assert "<th>law</th><th>steps</th><th>note</th>" in page and "<td>a &lt; b</td>" in page
    baselines = page[page.index('id="baselines"') :]
    assert "figures/phase_plane.png" in baselines and "<img " in baselines
    figures = page[page.index("<h2>Figures</h2>") : page.index("<h2>Analysis</h2>")]
    assert figures.count("<img ") == 3 and all(name in figures for name in THREE)


def test_a_run_without_episodes_or_learner_still_has_a_report(tmp_path, capsys):
    out = tmp_path / "run"
    root = Path(__file__).resolve().parent.parent
    assert main(["run", str(root / "scenarios" / "open_loop_slew.yaml"), "-o", str(out), "--no-progress"]) == 0
    capsys.readouterr()
    page = report(out, capsys)
    assert "This run has no episodes." in page and "No knowledge base in this run" in page
    assert "No figures" in page and "No <code>analysis.json</code>" in page


def bad_copy(tiny_run: Path, tmp_path: Path) -> Path:
    run = tmp_path / "bad"
    shutil.copytree(tiny_run, run)
    (run / "report.html").unlink(missing_ok=True)
    return run


def meta_only(path: Path) -> None:
    """A knowledge base with the right format and version but none of its tables."""
    path.unlink()
    with sqlite3.connect(path) as db:
        db.execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)")
        db.executemany("INSERT INTO meta VALUES (?, ?)", [("format", FORMAT), ("version", str(VERSION))])
    db.close()


@pytest.mark.parametrize(
    "case, damage, message",
    [
        ("no folder", lambda r: shutil.rmtree(r), "no such results folder"),
        ("no summary", lambda r: (r / "summary.json").unlink(), "not an astrobaby results folder (no summary.json"),
        ("summary not json", lambda r: (r / "summary.json").write_text("{\n  oops"), "summary.json:2: not valid JSON"),
        (
            "corrupt kb",
            lambda r: (r / "kb.sqlite").write_bytes(b"garbage" * 100),
            "kb.sqlite: not an astrobaby knowledge base",
        ),
        (
            "kb without tables",
            lambda r: meta_only(r / "kb.sqlite"),
            "kb.sqlite: damaged (table levels, table goal_links, table schemata, table typical, table events missing)",
        ),
        (
            "episodes not numbers",
            lambda r: (r / "episodes.csv").write_text("episode,steps\n0,10\n1,ten\n"),
            "episodes.csv:3: column steps: not a number",
        ),
        ("analysis not json", lambda r: (r / "analysis.json").write_text("[1,"), "analysis.json:1: not valid JSON"),
        ("analysis no sections", lambda r: (r / "analysis.json").write_text('{"run": "x"}'), "a list 'sections'"),
        (
            "section without title",
            lambda r: (r / "analysis.json").write_text('{"sections": [{"id": "a"}]}'),
            "sections[0].title: must be a string",
        ),
        (
            "section unknown key",
            lambda r: (r / "analysis.json").write_text('{"sections": [{"id": "a", "title": "A", "figure": []}]}'),
            "sections[0]: unknown key 'figure'",
        ),
        (
            "table of strings",
            lambda r: (r / "analysis.json").write_text('{"sections": [{"id": "a", "title": "A", "table": ["x"]}]}'),
            "sections[0].table: must be an object",
        ),
        (
            "missing figure",
            lambda r: (r / "analysis.json").write_text(
                '{"sections": [{"id": "a", "title": "A", "figures": ["figures/none.png"]}]}'
            ),
            "sections[0].figures[0]: figures/none.png: no such file",
        ),
        (
            "figure outside",
            lambda r: (r / "analysis.json").write_text(
                '{"sections": [{"id": "a", "title": "A", "figures": ["../x.png"]}]}'
            ),
            "figures[0]: ../x.png: must be a path inside the results folder",
        ),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tiny_run, tmp_path, capsys, case, damage, message):
    run = bad_copy(tiny_run, tmp_path)
    damage(run)
    before = {p.name: p.read_bytes() for p in run.glob("*") if p.is_file()} if run.exists() else {}
    assert main(["report", str(run)]) == 2, case
    err = capsys.readouterr().err
    assert err.startswith("astrobaby: error: ") and err.count("\n") == 1 and message in err, err
    assert not (run / "report.html").exists()
    after = {p.name: p.read_bytes() for p in run.glob("*") if p.is_file()} if run.exists() else {}
    assert after == before  # the run's files are left as they were


def test_an_output_that_cannot_be_written_is_one_line(tiny_run, tmp_path, capsys):
    target = tmp_path / "no such folder" / "r.html"
    assert main(["report", str(tiny_run), "-o", str(target)]) == 2
    err = capsys.readouterr().err
    assert err == f"astrobaby: error: {target}: cannot write the report (No such file or directory)\n"
    assert not target.parent.exists()


def chromium_or_skip() -> Path:
    if CHROMIUM.is_file():
        return CHROMIUM
    if os.environ.get("ASTROBABY_REQUIRE_CHROMIUM") == "1":
        pytest.fail(f"{CHROMIUM} is missing and ASTROBABY_REQUIRE_CHROMIUM=1 (apt-get install -y chromium)")
    pytest.skip(
        f"{CHROMIUM} is not installed (Debian package chromium); set ASTROBABY_REQUIRE_CHROMIUM=1 "
        "to make this a failure"
    )


def test_without_chromium_the_test_skips_unless_it_is_required(tmp_path, monkeypatch):
    monkeypatch.setattr(sys.modules[__name__], "CHROMIUM", tmp_path / "no-chromium")
    monkeypatch.delenv("ASTROBABY_REQUIRE_CHROMIUM", raising=False)
    with pytest.raises(pytest.skip.Exception, match="ASTROBABY_REQUIRE_CHROMIUM=1"):
        chromium_or_skip()
    monkeypatch.setenv("ASTROBABY_REQUIRE_CHROMIUM", "1")
    with pytest.raises(pytest.fail.Exception, match="is missing"):
        chromium_or_skip()


CHECK = """<script>
window.addEventListener("load", () => {
  const r = [...document.images].map(i => i.complete && i.naturalWidth > 0 && i.naturalHeight > 0);
  const out = document.createElement("pre");
  out.id = "image-check";
  out.textContent = JSON.stringify(r);
  document.body.appendChild(out);
});
</script>
"""


def test_headless_chromium_loads_every_figure(tiny_run, tmp_path, capsys):
    chromium = chromium_or_skip()
    page = report(tiny_run, capsys)
    probe = tmp_path / "probe.html"  # the report plus a script that checks its images
    probe.write_text(page.replace("</body>", CHECK + "</body>"), encoding="utf-8")
    cmd = [
        str(chromium),
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        "--disable-extensions",
        f"--user-data-dir={tmp_path / 'profile'}",
        "--virtual-time-budget=10000",
        "--dump-dom",
        probe.as_uri(),
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    assert done.returncode == 0, done.stderr[-2000:]
    found = re.search(r'<pre id="image-check">(.*?)</pre>', done.stdout)
    assert found, done.stdout[-2000:]
    loaded = json.loads(found.group(1))
    assert loaded == [True] * page.count("<img ") and len(loaded) == 4
