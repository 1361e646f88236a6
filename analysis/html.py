"""The small HTML helpers of the report pages (a run's, a sweep's): escaping, tables, figures, the page.

Every value is escaped on its way into the page, except a :class:`Markup` (HTML the page itself
made, such as a link).  Figures are embedded as base64 ``data:`` URIs and the CSS is inline, so a
page needs nothing else to be opened, mailed or archived.
"""

from __future__ import annotations

import base64
import html
from pathlib import Path
from typing import Any

import numpy as np

from .rundir import fmt

__all__ = ["IMAGES", "CSS", "Markup", "escape", "cell", "table", "pairs", "paragraphs", "image", "page"]

#: file suffix -> MIME type of the images a page embeds
IMAGES = {
    ".png": "image/png",
    ".svg": "image/svg+xml",
    ".jpg": "image/jpeg",
    ".jpeg": "image/jpeg",
    ".gif": "image/gif",
}
CSS = """
body { font-family: system-ui, sans-serif; max-width: 1000px; margin: 2em auto; padding: 0 1em; color: #222; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
table { border-collapse: collapse; margin: .5em 0 1em; font-size: .9em; }
th, td { border: 1px solid #ccc; padding: .25em .6em; text-align: left; vertical-align: top; }
th { background: #f2f2f2; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
code, .mono { font-family: ui-monospace, monospace; font-size: .9em; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: .9em; color: #555; } .note { color: #666; font-size: .9em; }
.error { color: #a00; font-weight: bold; } .wide { overflow-x: auto; }
"""


class Markup(str):
    """HTML made by the page itself (already escaped where needed): :func:`cell` puts it in as it is."""


def escape(value: Any) -> str:
    """``str(value)`` escaped for text and for attribute values."""
    return html.escape(str(value), quote=True)


def cell(value: Any) -> str:
    """One ``<td>``: numbers right-aligned with :func:`~astrobaby.analysis.rundir.fmt`, text escaped."""
    if isinstance(value, Markup):
        return f"<td>{value}</td>"
    num = isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool)
    value = float(value) if isinstance(value, np.floating) else value
    return f'<td class="num">{escape(fmt(value))}</td>' if num else f"<td>{escape(fmt(value))}</td>"


def table(header: list[str], rows: list[list[Any]]) -> str:
    """A table with a header row, scrolling sideways when wider than the page."""
    head = "".join(f"<th>{escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(cell(v) for v in row) + "</tr>" for row in rows)
    return f'<div class="wide"><table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table></div>'


def pairs(items: dict[str, Any]) -> str:
    """A two-column table: each key as a row header, its value beside it."""
    return (
        "<table><tbody>"
        + "".join(f"<tr><th>{escape(k)}</th>{cell(v)}</tr>" for k, v in items.items())
        + "</tbody></table>"
    )


def paragraphs(text: str) -> str:
    """``text`` as paragraphs (split at blank lines; line breaks kept)."""
    paras = [p for p in text.split("\n\n") if p.strip()]
    return "".join("<p>" + "<br>".join(escape(line) for line in p.splitlines()) + "</p>" for p in paras)


def image(root: Path, rel: str, caption: str) -> str:
    """The image ``root/rel`` embedded as a ``data:`` URI, with ``rel`` and ``caption`` under it."""
    path = root / rel
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    mime = IMAGES[path.suffix.lower()]
    return (
        f'<figure><img src="data:{mime};base64,{data}" alt="{escape(rel)}">'
        f"<figcaption><code>{escape(rel)}</code> {escape(caption)}</figcaption></figure>"
    )


def page(title: str, body: list[str]) -> str:
    """A whole HTML document: ``title`` (escaped here) and the ``body`` parts (HTML), CSS inline."""
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{escape(title)}</title>\n<style>{CSS}</style>\n</head>\n<body>\n"
        + "\n".join(body)
        + "\n</body>\n</html>\n"
    )
