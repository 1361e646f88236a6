"""``astrobaby report DIR [-o FILE]``: one self-contained HTML page about a run, or about a sweep.

A folder with ``sweep.json`` (written by ``astrobaby sweep``) gets the sweep's page
(:mod:`astrobaby.analysis.sweep_report`); any other folder must be a results folder of
``astrobaby run``, whose page is this module's:

What ran (``summary.json``), what was learned (each knowledge base: levels with
their goals and plans, goal links, top schemata, events), the episodes in
thirds (``episodes.csv``), every figure under ``DIR/figures/``, and the sections
of ``DIR/analysis.json`` when ``astrobaby analyze`` wrote one.  Figures are
embedded as base64 ``data:`` URIs and the CSS is inline: the file needs nothing
else to be opened, mailed or archived.  Every text taken from the run is escaped.

``analysis.json``: ``{"run": DIR, "sections": [{"id": str, "title": str,
"text": str, "table": {name: value} or [{column: value}, ...], "figures":
["figures/NAME.png", ...]}, ...]}``; ``text``, ``table`` and ``figures`` are
optional, other keys are refused.
"""

from __future__ import annotations

import argparse
import json
import os
import sqlite3
from pathlib import Path
from typing import Any

import numpy as np

from . import html
from .figures import FIGURES
from .rundir import RunDirError, check_run, finite, fmt, knowledge_bases, read_episodes, read_summary
from .sweep_report import render_sweep

__all__ = ["write_report", "render", "read_analysis"]

_SECTION_KEYS = {"id", "title", "text", "table", "figures"}
_CUMULATIVE = ("n_schemata", "n_killed")  # episodes.csv columns shown at the end of a part, not averaged


def cmd_report(args: argparse.Namespace) -> int:
    path = write_report(args.run, args.output, args.top)
    print(f"report -> {path}")
    return 0


def write_report(run: Path, output: Path | None = None, top: int = 5) -> Path:
    """Render the report of ``run`` into ``output`` (default ``run/report.html``).

    ``run`` is a sweep folder (it holds ``sweep.json``: the sweep's page) or a results folder of
    ``astrobaby run``; anything else is a :class:`RunDirError`.
    """
    run = Path(run)
    if (run / "sweep.json").is_file():
        page = render_sweep(run)
    else:
        if run.is_dir() and not (run / "summary.json").is_file():
            raise RunDirError(
                f"{run}: not an astrobaby results folder (no summary.json; make one with "
                "`astrobaby run SCENARIO -o DIR`) nor a sweep folder (no sweep.json; make one with "
                "`astrobaby sweep SWEEP.yaml -o DIR`)"
            )
        run = check_run(run)
        page = render(run, top)
    output = Path(output) if output is not None else run / "report.html"
    tmp = output.with_name(output.name + ".tmp")
    try:
        tmp.write_text(page, encoding="utf-8")
        tmp.replace(output)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise RunDirError(f"{output}: cannot write the report ({exc.strerror or exc})") from None
    return output


def render(run: Path, top: int = 5) -> str:
    """The report page of ``run`` as a string."""
    summary = read_summary(run)
    analysis = read_analysis(run)
    referenced = {os.path.normpath(f) for s in analysis for f in s.get("figures", [])}
    title = f"astrobaby run: {summary.get('scenario') or run.name}"
    body = [
        f"<h1>{html.escape(title)}</h1>",
        f'<p class="note">Results folder <code>{html.escape(run)}</code>. Sections: what ran; what was learned '
        "(the knowledge base: levels of resolution, their goals and plans, the best schemata, the events "
        "by which the network grew); the episodes; the figures; the analysis, when "
        "<code>astrobaby analyze</code> was run.</p>",
        _what_ran(summary),
        _learned(run, top),
        _episodes(read_episodes(run)),
        _figures(run, referenced),
        _analysis(run, analysis),
    ]
    return html.page(title, body)


# -- sections -----------------------------------------------------------------------


def _what_ran(s: dict[str, Any]) -> str:
    keys = [
        ("scenario", "scenario"),
        ("scenario_file", "scenario file"),
        ("status", "status"),
        ("error", "error"),
        ("seed", "seed"),
        ("steps", "steps"),
        ("step_size", "step (s)"),
        ("end_time", "end time (s)"),
        ("wall_time_s", "wall time (s)"),
        ("episodes", "episodes"),
        ("algorithm", "algorithm"),
        ("order", "order"),
        ("channel_permutation", "channel permutation"),
        ("resumed_from", "resumed from"),
        ("files", "files"),
        ("results", "written after the run"),
    ]
    items = {label: s[k] for k, label in keys if k in s}
    out = ["<h2>What ran</h2>", html.pairs(items)]
    ended = s.get("terminated") if isinstance(s.get("terminated"), dict) else {}
    if s.get("status") == "terminated":  # a component asked to end the simulation: a normal end
        out.insert(
            1,
            f'<p class="note">The run ended when {html.escape(ended.get("component", "a component"))} asked to end '
            f"the simulation, at t = {html.escape(ended.get('time', '?'))} s.</p>",
        )
    elif s.get("status") not in (None, "ok"):
        out.insert(1, f'<p class="error">The run did not finish: {html.escape(s.get("error", s.get("status")))}</p>')
    if isinstance(s.get("versions"), dict):
        out += ["<h3>Versions</h3>", html.pairs(s["versions"])]
    return "\n".join(out)


def _learned(run: Path, top: int) -> str:
    kbs = knowledge_bases(run)
    out = ["<h2>What was learned</h2>"]
    if not kbs:
        return out[0] + '<p class="note">No knowledge base in this run (no learner).</p>'
    from astrobaby.controller.knowledge import KnowledgeBase

    for path in kbs:
        kb = KnowledgeBase(path, fresh=False, read_only=True)
        try:
            out.append(_knowledge(kb, path.name, top))
        except sqlite3.DatabaseError as exc:
            raise RunDirError(f"{path}: a damaged knowledge base ({exc})") from None
        finally:
            kb.close()
    return "\n".join(out)


def _knowledge(kb, name: str, top: int) -> str:
    meta = kb.meta()
    out = [
        f"<h3>Knowledge base <code>{html.escape(name)}</code></h3>",
        f'<p class="note">At step {html.escape(meta.get("step", 0))}; '
        f"{html.escape(meta.get('killed', 0))} schemata killed. "
        "Levels coarsest first: each pursues its goal; its plan (found by generalization) is the goal it "
        "passes to the next finer level.</p>",
    ]
    levels = kb.rows("levels", "position")
    rows = []
    for r in levels:
        n, killed = kb.schema_count(r["id"])
        rows.append([r["id"], r["goal"], r["plan"] or "-", r["plan_n"], n, killed])
    out.append(html.table(["level", "goal", "plan", "plan uses", "schemata", "killed"], rows))
    links = kb.rows("goal_links", "coarse")
    if links:
        out += [
            "<h4>Goal links</h4>",
            html.table(
                ["coarse level", "finer level", "goal passed"], [[r["coarse"], r["fine"], r["goal"]] for r in links]
            ),
        ]
    for r in levels:
        best = kb.top_schemata(r["id"], top)
        if best:
            out.append(f"<h4>Top schemata of level {html.escape(r['id'])}</h4>")
            out.append(
                html.table(
                    ["#", "kind", "IF situation", "THEN action", "uses", "mean Δgoodness"],
                    [
                        [sid, "schema" if promoted else "baby", key, action, n, mean]
                        for sid, key, action, n, mean, promoted in best
                    ],
                )
            )
    return "\n".join(out) + _events(kb)


def _events(kb, limit: int = 200) -> str:
    rows = [
        [r["step"], r["kind"], r["level"], _detail(r["detail"])]
        for r in kb.rows("events")
        if not r["kind"].startswith("schema ")
    ]
    counts = {k: n for k, n in kb.event_counts().items() if k.startswith("schema ")}
    out = ["<h4>Events</h4>"]
    out.append(
        html.table(["step", "event", "level", "detail"], rows[:limit])
        if rows
        else '<p class="note">No level created, feature found or goal passed.</p>'
    )
    if len(rows) > limit:
        out.append(
            f'<p class="note">First {limit} of {len(rows)} events shown (<code>astrobaby kb show</code> lists all).</p>'
        )
    if counts:
        out.append(html.pairs({kind: n for kind, n in counts.items()}))
    return "\n".join(out)


def _detail(text: str) -> str:
    try:
        detail = json.loads(text)
    except (TypeError, json.JSONDecodeError):
        return str(text)
    if not isinstance(detail, dict):
        return fmt(detail)
    return "; ".join(f"{k} {fmt(v)}" for k, v in detail.items())


def _episodes(ep: dict[str, np.ndarray] | None) -> str:
    out = ["<h2>Episodes</h2>"]
    if ep is None:
        return out[0] + '<p class="note">This run has no episodes.</p>'
    n = len(ep["episode"])
    cols = [c for c in ep if c not in ("episode", "start_step")]
    parts = [(f"episodes {a + 1}-{b}", slice(a, b)) for a, b in _thirds(n)] + [("all", slice(0, n))]
    header = ["part", "episodes"] + [
        c if c in _CUMULATIVE else "reached (fraction)" if c == "reached" else f"mean {c}" for c in cols
    ]
    if "t_optimal" in ep:
        header.append("median steps / t_optimal (reached)")
    rows = []
    for label, sl in parts:
        row = [label, sl.stop - sl.start] + [_part_value(ep, c, sl) for c in cols]
        if "t_optimal" in ep:
            ok = (ep["reached"][sl] > 0.5) & (ep["t_optimal"][sl] > 0)
            ratio = ep["steps"][sl][ok] / ep["t_optimal"][sl][ok]
            row.append(float(np.median(ratio)) if ratio.size else None)
        rows.append(row)
    out.append(
        f'<p class="note">{n} episodes, in thirds. <code>reached</code> is the fraction of episodes '
        "that reached the goal; <code>distance_per_step</code> is the paper's learning-curve value "
        "(start distance / steps, higher is better); schema counts are at the end of each part.</p>"
    )
    out.append(html.table(header, rows))
    return "\n".join(out)


def _thirds(n: int) -> list[tuple[int, int]]:
    edges = [round(n * k / 3) for k in range(4)]
    return [(a, b) for a, b in zip(edges, edges[1:]) if b > a]


def _part_value(ep: dict[str, np.ndarray], column: str, sl: slice) -> float | None:
    values = finite(ep[column][sl])
    if not values.size:
        return None
    return float(values[-1]) if column in _CUMULATIVE else float(values.mean())


def _figures(run: Path, referenced: set[str]) -> str:
    found = (
        sorted(p for p in (run / "figures").glob("*") if p.suffix.lower() in html.IMAGES)
        if (run / "figures").is_dir()
        else []
    )
    rels = [os.path.normpath(p.relative_to(run)) for p in found]
    shown = [r for r in rels if r not in referenced]
    out = ["<h2>Figures</h2>"]
    if not rels:
        return out[0] + '<p class="note">No figures in <code>figures/</code>.</p>'
    order = {name: i for i, name in enumerate(FIGURES)}
    shown.sort(key=lambda r: (order.get(Path(r).name, len(order)), r))
    out += [html.image(run, r, FIGURES.get(Path(r).name, "")) for r in shown]
    if len(shown) < len(rels):
        out.append('<p class="note">The other figures are shown with the analysis sections below.</p>')
    return "\n".join(out)


def _analysis(run: Path, sections: list[dict[str, Any]]) -> str:
    if not sections:
        return (
            '<h2>Analysis</h2><p class="note">No <code>analysis.json</code> (run '
            f"<code>astrobaby analyze {html.escape(run)}</code> for it).</p>"
        )
    out = ["<h2>Analysis</h2>"]
    for s in sections:
        out.append(f'<h3 id="{html.escape(s["id"])}">{html.escape(s["title"])}</h3>')
        if s.get("text"):
            out.append(html.paragraphs(s["text"]))
        table = s.get("table")
        if isinstance(table, dict) and table:
            out.append(html.pairs(table))
        elif isinstance(table, list) and table:
            cols = list(dict.fromkeys(k for row in table for k in row))
            out.append(html.table(cols, [[row.get(c) for c in cols] for row in table]))
        out += [html.image(run, f, "") for f in s.get("figures", [])]
    return "\n".join(out)


def read_analysis(run: Path) -> list[dict[str, Any]]:
    """The sections of ``run/analysis.json`` (``[]`` when there is none), checked; :class:`RunDirError` if bad."""
    path = run / "analysis.json"
    if not path.is_file():
        return []
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise RunDirError(f"{path}:{exc.lineno}: not valid JSON ({exc.msg})") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise RunDirError(f"{path}: cannot be read ({exc})") from None
    sections = data.get("sections") if isinstance(data, dict) else None
    if not isinstance(sections, list):
        raise RunDirError(f"{path}: must be an object with a list 'sections'")
    for i, s in enumerate(sections):
        _check_section(run, path, f"sections[{i}]", s)
    return sections


def _check_section(run: Path, path: Path, where: str, s: Any) -> None:
    def bad(what: str) -> RunDirError:
        return RunDirError(f"{path}: {where}{what}")

    if not isinstance(s, dict):
        raise bad(f": must be an object, got {type(s).__name__}")
    if unknown := sorted(set(s) - _SECTION_KEYS):
        raise bad(f": unknown key {unknown[0]!r} (known: {', '.join(sorted(_SECTION_KEYS))})")
    for key in ("id", "title"):
        if not isinstance(s.get(key), str):
            raise bad(f".{key}: must be a string")
    if "text" in s and not isinstance(s["text"], str):
        raise bad(".text: must be a string")
    table = s.get("table")
    if table is not None and not (
        isinstance(table, dict) or (isinstance(table, list) and all(isinstance(r, dict) for r in table))
    ):
        raise bad(".table: must be an object or a list of objects")
    figures = s.get("figures", [])
    if not isinstance(figures, list) or not all(isinstance(f, str) for f in figures):
        raise bad(".figures: must be a list of paths")
    for j, f in enumerate(figures):
        target = (run / f).resolve()
        if Path(f).is_absolute() or not target.is_relative_to(run.resolve()):
            raise bad(f".figures[{j}]: {f}: must be a path inside the results folder")
        if target.suffix.lower() not in html.IMAGES:
            raise bad(f".figures[{j}]: {f}: not an image ({', '.join(html.IMAGES)})")
        if not target.is_file():
            raise bad(f".figures[{j}]: {f}: no such file")
