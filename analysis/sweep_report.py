"""The report page of a sweep folder (``astrobaby report DIR`` when ``DIR/sweep.json`` exists).

What ran (``sweep.json``: the sweep, its cases with their overrides), the failed runs with their
errors, the summary over the seeds (``summary.csv``), every run (``sweep.csv``; a run links to its
own page, ``runs/<case>/<seed>/report.html``, when that page exists), and the figures under
``DIR/figures/``.  Self-contained and escaped as a run's page (:mod:`astrobaby.analysis.html`).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any
from urllib.parse import quote

from astrobaby.sweep.figures import FIGURES, read_sweep_json
from astrobaby.sweep.statistics import CONFIDENCE, read_summary_csv
from astrobaby.sweep.tables import FIGURES as RUN_FIGURES
from astrobaby.sweep.tables import read_sweep_csv

from . import html
from .rundir import RunDirError

__all__ = ["render_sweep"]

_HEAD = ("case", "baseline", "seed")
_TAIL = ("status", "run", "error")


def render_sweep(folder: Path) -> str:
    """The report page of the sweep folder ``folder`` as a string."""
    folder = Path(folder)
    sweep = read_sweep_json(folder)
    rows = _read(folder / "sweep.csv", read_sweep_csv)
    summary = _read(folder / "summary.csv", read_summary_csv)
    title = f"astrobaby sweep: {sweep.get('name') or folder.name}"
    body = [
        f"<h1>{html.escape(title)}</h1>",
        f'<p class="note">Sweep folder <code>{html.escape(folder)}</code>. Sections: what ran; the failed runs, '
        "if any; the summary of each case over its seeds; every run; the figures.</p>",
        _what_ran(sweep, rows),
        _failed(rows or []),
        _summary(summary),
        _runs(folder, rows),
        _figures(folder),
    ]
    return html.page(title, body)


def _read(path: Path, reader) -> list[dict[str, Any]] | None:
    """The rows ``reader`` gives for ``path``; None when there is no such file."""
    if not path.is_file():
        return None
    try:
        return reader(path)
    except (OSError, UnicodeDecodeError, KeyError, ValueError) as exc:
        raise RunDirError(f"{path}: cannot be read ({type(exc).__name__}: {exc})") from None


def _what_ran(sweep: dict[str, Any], rows: list[dict[str, Any]] | None) -> str:
    keys = [
        ("name", "name"),
        ("sweep_file", "sweep file"),
        ("started", "started"),
        ("finished", "finished"),
        ("seeds", "seeds"),
        ("steps", "steps (--steps)"),
        ("window", "learning-curve window (steps)"),
        ("workers", "workers"),
        ("scheduler", "scheduler"),
    ]
    items = {label: sweep[k] for k, label in keys if k in sweep}
    if sweep.get("finished") is None:
        items["finished"] = "not finished (running, or stopped)"
    if sweep.get("steps") is None:
        items["steps (--steps)"] = "as each scenario says"
    if rows is not None:
        status = {s: sum(r.get("status") == s for r in rows) for s in dict.fromkeys(r.get("status") for r in rows)}
        items["runs"] = f"{len(rows)}: " + ", ".join(f"{n} {s}" for s, n in status.items()) if rows else "none yet"
    out = ["<h2>What ran</h2>", html.pairs(items), "<h3>Cases</h3>"]
    cases = [
        [
            c["case"],
            c.get("baseline") or "-",
            c.get("scenario"),
            c.get("overrides") or "-",
            c.get("steps"),
            c.get("random"),
        ]
        for c in sweep["cases"]
    ]
    out.append(html.table(["case", "baseline", "scenario", "overrides", "steps", "ratio against"], cases))
    return "\n".join(out)


def _failed(rows: list[dict[str, Any]]) -> str:
    failed = [r for r in rows if r.get("status") != "ok"]
    if not failed:
        return ""
    return "\n".join(
        [
            "<h2>Failed runs</h2>",
            f'<p class="error">{len(failed)} of {len(rows)} runs did not finish; they are left out of the summary '
            "and the figures.</p>",
            html.table(
                ["case", "baseline", "seed", "status", "run", "error"],
                [
                    [
                        r["case"],
                        r.get("baseline") or "-",
                        r["seed"],
                        r.get("status"),
                        r.get("run") or "-",
                        html.Markup(f'<span class="error">{html.escape(r.get("error") or "(no message)")}</span>'),
                    ]
                    for r in failed
                ],
            ),
        ]
    )


def _summary(summary: list[dict[str, Any]] | None) -> str:
    out = ["<h2>Summary over the seeds</h2>"]
    if summary is None:
        return out[0] + '<p class="note">No <code>summary.csv</code> (it is written when the sweep ends).</p>'
    out.append(
        f'<p class="note">Per figure and case, over the runs that finished with a value (n): the median, '
        f"the range and a {CONFIDENCE:.0%} bootstrap percentile interval of the median (empty below two "
        "runs). The figures are each run's, over the last fifth of its episodes.</p>"
    )
    order = {f: i for i, f in enumerate(RUN_FIGURES)}
    rows = sorted(summary, key=lambda r: order.get(r["figure"], len(order)))  # stable: cases keep their order
    out.append(
        html.table(
            ["figure", "case", "baseline", "n", "median", "min", "max", "CI low", "CI high"],
            [
                [
                    r["figure"],
                    r["case"],
                    r.get("baseline") or "-",
                    r["n"],
                    r["median"],
                    r["min"],
                    r["max"],
                    r["ci_low"],
                    r["ci_high"],
                ]
                for r in rows
            ],
        )
    )
    return "\n".join(out)


def _runs(folder: Path, rows: list[dict[str, Any]] | None) -> str:
    out = ["<h2>Runs</h2>"]
    if rows is None:
        return out[0] + '<p class="note">No <code>sweep.csv</code> yet (no run has finished).</p>'
    overrides = [k for k in (rows[0] if rows else {}) if k not in (*_HEAD, *RUN_FIGURES, *_TAIL)]
    header = [*_HEAD, *overrides, *RUN_FIGURES, *_TAIL]
    out.append(
        '<p class="note">One row per run; overrides as JSON; a run links to its own report where '
        "<code>astrobaby report</code> wrote one.</p>"
    )
    lines = []
    for r in rows:
        cells = [r.get(k) for k in header]
        cells[header.index("baseline")] = r.get("baseline") or "-"
        cells[header.index("run")] = _run_link(folder, r.get("run") or "")
        if r.get("status") != "ok":
            cells[header.index("status")] = html.Markup(f'<span class="error">{html.escape(r.get("status"))}</span>')
        lines.append(cells)
    out.append(html.table(header, lines))
    return "\n".join(out)


def _run_link(folder: Path, run: str) -> str:
    """The run's folder, linked (relative) to its report page when there is one inside the sweep folder."""
    if not run:
        return "-"
    page = folder / run / "report.html"
    if not page.is_file() or not page.resolve().is_relative_to(folder.resolve()):
        return run
    href = quote(f"{Path(run).as_posix()}/report.html", safe="/")
    return html.Markup(f'<a href="{html.escape(href)}">{html.escape(run)}</a>')


def _figures(folder: Path) -> str:
    out = ["<h2>Figures</h2>"]
    found = (
        sorted(p for p in (folder / "figures").glob("*") if p.suffix.lower() in html.IMAGES)
        if (folder / "figures").is_dir()
        else []
    )
    if not found:
        return out[0] + '<p class="note">No figures in <code>figures/</code>.</p>'
    order = {name: i for i, name in enumerate(FIGURES)}
    rels = sorted(
        (os.path.normpath(p.relative_to(folder)) for p in found), key=lambda r: (order.get(Path(r).name, len(order)), r)
    )
    out += [html.image(folder, r, FIGURES.get(Path(r).name, "")) for r in rels]
    return "\n".join(out)
