"""``astrobaby kb show KB.sqlite [--top N] [--dot FILE] [--all]``: what a learner knows.

Prints the levels with their goals and plans (coarsest first; numbered from 1,
as the events and their details number them), the goal links (the level that
passed each goal -> the level pursuing it), the top schemata of each level, and
the events with the step at which they happened; ``--dot`` writes the semantic
network for Graphviz.

A level whose channels flap makes a ``channels chosen`` event at each change, tens of them in a
run: of each level's, the first and the last :data:`KEEP` are shown, with one line for the ones
between (``--all`` shows every event).
"""

from __future__ import annotations

import argparse
import json
import sqlite3

from astrobaby.cosim.errors import ParameterError

from .knowledge import KnowledgeBase, check_file

__all__ = ["show", "dot"]

#: of a level's ``channels chosen`` events, the first and the last this many are shown
KEEP = 2


def cmd_show(args: argparse.Namespace) -> int:
    check_file(args.kb)
    kb = KnowledgeBase(args.kb, fresh=False, read_only=True)
    try:
        text, network = show(kb, args.top, every=args.all), dot(kb) if args.dot else None
    except sqlite3.Error as exc:  # damage SQLite's quick check does not see: a value it cannot read as text
        raise ParameterError(f"knowledge base {args.kb}: damaged ({' '.join(str(exc).split())})") from None
    finally:
        kb.close()
    print(text)
    if network is not None:
        args.dot.write_text(network, encoding="utf-8")
        print(f"semantic network -> {args.dot}")
    return 0


def show(kb: KnowledgeBase, top: int = 5, every: bool = False) -> str:
    meta = kb.meta()
    lines = [
        f"knowledge base {kb.path} (format {meta.get('format')} v{meta.get('version')}, "
        f"step {meta.get('step', 0)}, killed {meta.get('killed', 0)})",
        "",
        "levels (coarsest first):",
    ]
    for r in kb.rows("levels", "position"):
        within = meta.get("within")
        serves = within.get(str(r["id"])) if isinstance(within, dict) else None
        lines.append(
            f"  level {r['id']}: goal {r['goal']}"
            + (f"\n      plan {r['plan']} [n={r['plan_n']}]" if r["plan"] else "")
            + (f"\n      stage 3: acts inside level {serves}'s band where that level has no rule" if serves else "")
        )
        lines.append(
            f"      experience statistics in {kb.typical_cells(r['id'])} situation cells; commands "
            + _commands(meta.get("commands"), r["id"])
            + _excluded(meta.get("excluded"), r["id"])
        )
        count, killed = kb.schema_count(r["id"])
        lines.append(f"      {count} schemata ({killed} killed)" + ("; top:" if count else ""))
        for sid, key, action, n, mean, promoted in kb.top_schemata(r["id"], top):
            tag = "schema" if promoted else "baby"
            mean = f"{mean:.3g}" if isinstance(mean, (int, float)) else repr(mean)
            lines.append(f"        #{sid} {tag} IF {key} THEN {action}  (n={n}, mean dgoodness {mean})")
    links = kb.rows("goal_links", "coarse")
    if links:
        lines += ["", "goal links:"] + [f"  level {r['coarse']} -> level {r['fine']}: {r['goal']}" for r in links]
    lines += ["", "events:"]
    events = [r for r in kb.rows("events") if r["kind"] not in ("schema promoted", "schema killed")]
    chosen: dict = {}  # per level, the positions of its channels chosen events
    for i, r in enumerate(events):
        if r["kind"] == "channels chosen":
            chosen.setdefault(r["level"], []).append(i)
    folded = {} if every else {lv: at[KEEP:-KEEP] for lv, at in chosen.items() if len(at) > 2 * KEEP + 1}
    hidden = {i for at in folded.values() for i in at}
    for i, r in enumerate(events):
        if i not in hidden:
            lines.append(f"  step {r['step']!s:>7}: {r['kind']} (level {r['level']}) {_detail(r['detail'])}")
            continue
        at = folded[r["level"]]
        if i == at[0]:
            first, last = r["step"], events[at[-1]]["step"]
            lines.append(
                f"  {'…':>12}  {len(at)} more channels chosen (level {r['level']}), steps {first}–{last} (--all shows them)"
            )
    for kind, n in kb.event_counts().items():
        if kind.startswith("schema "):
            lines.append(f"  {n} x {kind}")
    return "\n".join(lines)


def _commands(commands, level: int) -> str:
    """The channels a level commands, from the ``commands`` meta record (shown as it is when damaged)."""
    mine = commands.get(str(level)) if isinstance(commands, dict) else commands
    if mine is None:
        return "every channel it knows"
    if isinstance(commands, dict) and isinstance(mine, list):
        return f"channels {[i for i, c in enumerate(mine) if c]}"
    return f"? (damaged: meta commands is {' '.join(json.dumps(commands).split())[:60]})"


def _excluded(excluded, level: int) -> str:
    """The channels taken from a level for good (``excluded`` meta record), if any."""
    mine = excluded.get(str(level)) if isinstance(excluded, dict) else None
    if not isinstance(mine, list) or not any(mine):
        return ""
    return f"; taken from it (no progress): channels {[i for i, c in enumerate(mine) if c]}"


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
