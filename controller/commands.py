"""The learner's commands, ``kb show`` and ``export controller``: their arguments only.

:mod:`astrobaby.controller.kbshow` and :mod:`astrobaby.controller.export` run them.
"""

from __future__ import annotations

from pathlib import Path

from astrobaby.cosim.commands import component_arguments, lazy

__all__ = ["add_kb", "add_export"]


def add_kb(sub) -> None:
    kb = sub.add_parser("kb", help="inspect a learner's knowledge base")
    kinds = kb.add_subparsers(dest="kb_command", required=True, metavar="KB_COMMAND")
    s = kinds.add_parser("show", help="levels, goals, top schemata and events of a kb.sqlite")
    s.add_argument("kb", type=Path)
    s.add_argument("--top", type=int, default=5, help="schemata shown per level")
    s.add_argument("--dot", type=Path, help="also write the semantic network as Graphviz dot")
    s.add_argument(
        "--all",
        action="store_true",
        help="print every event (else a level's channels chosen events are folded to its first and last two)",
    )
    s.set_defaults(func=lazy("astrobaby.controller.kbshow", "cmd_show"))


def add_export(kinds) -> None:
    p = kinds.add_parser("controller", help="the schema learner with the knowledge base of a run")
    p.add_argument("--kb", type=Path, required=True, metavar="DIR/kb.sqlite", help="the run's knowledge base")
    p.add_argument("--frozen", action="store_true", help="act on what it knows, learn nothing")
    p.add_argument(
        "--scenario",
        type=Path,
        help="take the learner's parameters from this scenario (default: the one DIR/summary.json names)",
    )
    component_arguments(p, "schema-learner", Path("fmus/build/AstroBabyController.fmu"))
    p.set_defaults(func=lazy("astrobaby.controller.export", "cmd_controller"))
