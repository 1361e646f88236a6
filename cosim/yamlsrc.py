"""YAML with line numbers, so that errors can say ``file:line: field: ...``.

:func:`load` returns the plain Python data and a :class:`Lines` index from a
path of keys/indices (``("components", "robot", "parameters", "mass")``) to the
1-based line where that node starts.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from .errors import ScenarioError

__all__ = ["Lines", "load", "where"]


class Lines:
    """Line numbers of the nodes of one YAML document."""

    def __init__(self, source: str, table: dict[tuple, int]):
        self.source = source
        self._table = table

    def line(self, path: tuple) -> int | None:
        """Line of ``path``, or of its longest prefix that exists in the file."""
        path = tuple(path)
        while path:
            if path in self._table:
                return self._table[path]
            path = path[:-1]
        return self._table.get((), None)

    def where(self, path: tuple) -> str:
        """``"file:line"`` for ``path``."""
        line = self.line(path)
        return f"{self.source}:{line}" if line else self.source


def where(lines: Lines, path: tuple, message: str) -> str:
    """``"file:line: dotted.path: message"``."""
    dotted = format_path(path)
    return f"{lines.where(path)}: {dotted + ': ' if dotted else ''}{message}"


def format_path(path: tuple) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


def _walk(node: yaml.Node, path: tuple, table: dict[tuple, int], source: str) -> None:
    table.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        seen: dict[Any, int] = {}
        for key, value in node.value:
            k, line = key.value, key.start_mark.line + 1
            if isinstance(key, yaml.ScalarNode) and k in seen:  # YAML would keep the last silently
                raise ScenarioError(
                    f"{source}:{line}: {format_path(path + (k,))}: duplicate key (first on line {seen[k]})"
                )
            seen[k] = line
            table[path + (k,)] = line
            _walk(value, path + (k,), table, source)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _walk(item, path + (i,), table, source)


def loads(text: str, source: str = "<string>") -> tuple[Any, Lines]:
    """Parse YAML text; :class:`ScenarioError` with the line on a syntax error."""
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = f":{mark.line + 1}" if mark else ""
        problem = exc.problem or exc.context or "invalid YAML"
        raise ScenarioError(f"{source}{line}: YAML syntax error: {problem}") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{source}: YAML syntax error: {exc}") from None
    table: dict[tuple, int] = {}
    if node is not None:
        _walk(node, (), table, source)
    return data, Lines(source, table)


def load(path: str | Path) -> tuple[Any, Lines]:
    """Read and parse a YAML file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read: {exc.strerror or exc}") from None
    return loads(text, str(path))
