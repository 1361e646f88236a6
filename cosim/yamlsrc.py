"""YAML with line numbers, so that errors can say ``file:line: field: ...``.

:func:`load` returns the plain Python data and a :class:`Lines` index from a
path of keys/indices (``("components", "robot", "parameters", "mass")``) to the
1-based line where that node starts.

The loader is PyYAML's safe loader, with limits, so that no file -- written by
hand, shared, or hostile -- gets past it as anything but data or one line of error:

- the text must be UTF-8, and free of NUL and the other characters YAML forbids
  (the line of the first offending byte is named);
- an alias may not refer to a node that contains it (``a: &a [*a]``), and aliases
  may add at most :data:`MAX_ALIAS_NODES` nodes to the document in all (counted on
  PyYAML's node graph as it is composed, before anything is expanded: a "billion
  laughs" header of nested aliases is refused at the alias that passes the bound,
  in milliseconds).  Sharing a block of settings with ``<<: *defaults`` costs its
  size at each use, far below the bound;
- nesting, aliases expanded, is at most :data:`MAX_DEPTH` levels;
- numbers in exponent form without a dot or a signed exponent (``1e-4``,
  ``2.5e3``) are floats, as YAML 1.2 has them (PyYAML, a YAML 1.1 reader, would
  read them as strings); everything else resolves as in YAML 1.1;
- a scalar PyYAML cannot convert (``2001-13-45``, ``0x_``) is an error on its line.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from .errors import ScenarioError

__all__ = ["Lines", "load", "loads", "where", "MAX_ALIAS_NODES", "MAX_DEPTH"]

#: nodes that aliases may add to a document, in all (each use of an alias adds the size of what it names)
MAX_ALIAS_NODES = 10_000
#: levels of nesting, aliases expanded
MAX_DEPTH = 100

# YAML 1.2's float in exponent form (YAML 1.1 needs a dot and a signed exponent)
_FLOAT_12 = re.compile(r"^[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)[eE][-+]?[0-9]+$")


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader that refuses recursive aliases, alias bombs and deep nesting (module docstring)."""

    def __init__(self, text: str, source: str):
        self.source = source
        self._depth = 0
        self._open: set[str] = set()  # anchors of the nodes being composed
        self._extent: dict[int, tuple[int, int]] = {}  # id(node) -> (nodes, depth) with aliases expanded
        self._added = 0  # nodes added by aliases so far
        super().__init__(text)

    def _refuse(self, mark, message: str) -> ScenarioError:
        return ScenarioError(f"{self.source}:{mark.line + 1}: {message}")

    def compose_node(self, parent, index):
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent):
            target = self.anchors.get(event.anchor)
            if event.anchor in self._open:
                raise self._refuse(event.start_mark, f"recursive alias *{event.anchor} (it names a node that holds it)")
            if target is not None:
                nodes, depth = self._extent[id(target)]
                self._added += nodes
                if self._added > MAX_ALIAS_NODES:
                    raise self._refuse(
                        event.start_mark,
                        f"alias *{event.anchor}: aliases expand the document by more than {MAX_ALIAS_NODES} nodes",
                    )
                if self._depth + depth > MAX_DEPTH:
                    raise self._refuse(
                        event.start_mark, f"alias *{event.anchor}: nested deeper than {MAX_DEPTH} levels"
                    )
            return super().compose_node(parent, index)  # an undefined alias: PyYAML's error
        if self._depth >= MAX_DEPTH:
            raise self._refuse(event.start_mark, f"nested deeper than {MAX_DEPTH} levels")
        anchor = getattr(event, "anchor", None)
        if anchor is not None:
            self._open.add(anchor)
        self._depth += 1
        try:
            node = super().compose_node(parent, index)
        finally:
            self._depth -= 1
            self._open.discard(anchor)
        children = node.value if isinstance(node, yaml.SequenceNode) else ()
        if isinstance(node, yaml.MappingNode):
            children = [n for pair in node.value for n in pair]
        extents = [self._extent[id(c)] for c in children]
        self._extent[id(node)] = (1 + sum(e[0] for e in extents), 1 + max((e[1] for e in extents), default=0))
        return node

    def construct_object(self, node, deep=False):
        try:
            return super().construct_object(node, deep)
        except ScenarioError:
            raise
        except (ValueError, OverflowError) as exc:  # a scalar that matched a pattern but does not convert
            kind = node.tag.rpartition(":")[2]
            if not isinstance(node.value, str):
                raise self._refuse(node.start_mark, f"cannot read this {kind}: {exc}") from None
            text = node.value if len(node.value) <= 40 else node.value[:37] + "..."
            raise self._refuse(node.start_mark, f"cannot read {text!r} as {kind}: {str(exc).split(';')[0]}") from None


_Loader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_12, list("-+0123456789."))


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

    def holds(self, path: tuple) -> bool:
        """Whether ``path`` itself is in the file (not only a prefix of it)."""
        return tuple(path) in self._table

    def where(self, path: tuple) -> str:
        """``"file:line"`` for ``path``."""
        line = self.line(path)
        return f"{self.source}:{line}" if line else self.source


def where(lines: Lines, path: tuple, message: str) -> str:
    """``"file:line: dotted.path: message"``."""
    dotted = format_path(path)
    return f"{lines.where(path)}: {dotted + ': ' if dotted else ''}{message}"


_NAME = re.compile(r"[\w\-]+")  # a key shown as it is in a field path; any other is quoted


def format_path(path: tuple) -> str:
    """``("components", "robot", "x", 0)`` -> ``components.robot.x[0]``; a key that is no plain name is quoted."""
    out = ""
    for p in path:
        if isinstance(p, int):
            out += f"[{p}]"
            continue
        p = str(p) if _NAME.fullmatch(str(p)) else repr(p)
        out += f".{p}" if out else p
    return out


def _walk(node: yaml.Node, path: tuple, table: dict[tuple, int], source: str) -> None:
    table.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        seen: dict[Any, int] = {}
        for key, value in node.value:
            line = key.start_mark.line + 1
            if not isinstance(key, yaml.ScalarNode):
                at = f"{format_path(path)}: " if path else ""
                raise ScenarioError(f"{source}:{line}: {at}a key must be a plain value, not a list or a mapping")
            k = key.value
            if k in seen:  # YAML would keep the last silently
                raise ScenarioError(
                    f"{source}:{line}: {format_path(path + (k,))}: duplicate key (first on line {seen[k]})"
                )
            seen[k] = line
            table[path + (k,)] = line
            _walk(value, path + (k,), table, source)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _walk(item, path + (i,), table, source)


def _decode(raw: bytes, source: str) -> str:
    """``raw`` as UTF-8 text; :class:`ScenarioError` at the line of the first byte that is not."""
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        column = exc.start - (raw.rfind(b"\n", 0, exc.start) + 1) + 1
        raise ScenarioError(
            f"{source}:{line}: not UTF-8 text (byte 0x{raw[exc.start]:02x} at column {column})"
        ) from None


def _forbidden(exc: yaml.reader.ReaderError, text: str, source: str) -> ScenarioError:
    """A character YAML does not allow (NUL, other control characters) as ``file:line: ...``."""
    line = text.count("\n", 0, exc.position) + 1
    what = "a NUL byte" if exc.character == 0 else f"the control character U+{exc.character:04X}"
    return ScenarioError(f"{source}:{line}: {what} is not allowed in YAML")


def loads(text: str, source: str = "<string>") -> tuple[Any, Lines]:
    """Parse YAML text; :class:`ScenarioError` with the line on a syntax error or a refused input."""
    table: dict[tuple, int] = {}
    try:
        loader = _Loader(text, source)
    except yaml.reader.ReaderError as exc:
        raise _forbidden(exc, text, source) from None
    try:
        node = loader.get_single_node()
        if node is not None:
            _walk(node, (), table, source)  # before constructing: PyYAML merges '<<' keys into the nodes
        data = loader.construct_document(node) if node is not None else None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = f":{mark.line + 1}" if mark else ""
        problem = exc.problem or exc.context or "invalid YAML"
        raise ScenarioError(f"{source}{line}: YAML syntax error: {problem}") from None
    except yaml.reader.ReaderError as exc:
        raise _forbidden(exc, text, source) from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{source}: YAML syntax error: {str(exc).splitlines()[0]}") from None
    finally:
        loader.dispose()
    return data, Lines(source, table)


def load(path: str | Path) -> tuple[Any, Lines]:
    """Read and parse a YAML file (UTF-8)."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read: {exc.strerror or exc}") from None
    return loads(_decode(raw, str(path)), str(path))
