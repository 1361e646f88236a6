"""``astrobaby kb show KB.sqlite [--dot FILE]``: what a learner knows.

Prints the levels with their goals and plans (coarsest first; numbered from 1,
as the events and their details number them), the goal links (the level that
passed each goal -> the level pursuing it), the top schemata of each level, and
the events with the step at which they happened; ``--dot`` writes the semantic
network for Graphviz.
"""

from __future__ import annotations

import argparse
import json

from .knowledge import KnowledgeBase, check_file

__all__ = ["show", "dot"]


def cmd_show(args: argparse.Namespace) -> int:
    check_file(args.kb)
    kb = KnowledgeBase(args.kb, fresh=False, read_only=True)
    try:
        print(show(kb, args.top))
        if args.dot:
            args.dot.write_text(dot(kb), encoding="utf-8")
            print(f"semantic network -> {args.dot}")
    finally:
        kb.close()
    return 0


def show(kb: KnowledgeBase, top: int = 5) -> str:
    meta = kb.meta()
    lines = [
        f"knowledge base {kb.path} (format {meta.get('format')} v{meta.get('version')}, "
        f"step {meta.get('step', 0)}, killed {meta.get('killed', 0)})",
        "",
        "levels (coarsest first):",
    ]
    for r in kb.rows("levels", "position"):
        lines.append(
            f"  level {r['id']}: goal {r['goal']}"
            + (f"\n      plan {r['plan']} [n={r['plan_n']}]" if r["plan"] else "")
        )
        commands = (meta.get("commands") or {}).get(str(r["id"]))
        lines.append(
            f"      experience statistics in {kb.typical_cells(r['id'])} situation cells; commands "
            + ("every channel it knows" if commands is None else f"channels {[i for i, c in enumerate(commands) if c]}")
        )
        count, killed = kb.schema_count(r["id"])
        lines.append(f"      {count} schemata ({killed} killed); top:")
        for sid, key, action, n, mean, promoted in kb.top_schemata(r["id"], top):
            tag = "schema" if promoted else "baby"
            lines.append(f"        #{sid} {tag} IF {key} THEN {action}  (n={n}, mean dgoodness {mean:.3g})")
    links = kb.rows("goal_links", "coarse")
    if links:
        lines += ["", "goal links:"] + [f"  level {r['coarse']} -> level {r['fine']}: {r['goal']}" for r in links]
    lines += ["", "events:"]
    for r in kb.rows("events"):
        if r["kind"] in ("schema promoted", "schema killed"):
            continue
        lines.append(f"  step {r['step']:>7}: {r['kind']} (level {r['level']}) {_detail(r['detail'])}")
    for kind, n in kb.event_counts().items():
        if kind.startswith("schema "):
            lines.append(f"  {n} x {kind}")
    return "\n".join(lines)


def _detail(text: str) -> str:
    """An event's detail (JSON) as a reader reads it: ``±`` as itself, not ``\\u00b1``."""
    try:
        return json.dumps(json.loads(text), ensure_ascii=False)
    except (TypeError, json.JSONDecodeError):
        return str(text)


def dot(kb: KnowledgeBase) -> str:
    """The semantic network: levels (boxes) linked by the goals they pass, with their plans."""
    out = ["digraph knowledge {", "  rankdir=TB;", '  node [shape=box, fontname="Helvetica"];']
    for r in kb.rows("levels", "position"):
        label = f"level {r['id']}\\n{r['goal']}" + (f"\\n{r['plan']}" if r["plan"] else "")
        out.append(f'  L{r["id"]} [label="{label.replace(chr(34), chr(39))}"];')
    for r in kb.rows("goal_links", "coarse"):
        out.append(f'  L{r["coarse"]} -> L{r["fine"]} [label="{r["goal"]}"];')
    out.append("}")
    return "\n".join(out) + "\n"
