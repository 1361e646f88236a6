"""Situation search, coarse to fine over nested quantization levels.

Sec. II-B(2)(a), *Search time*: "it is possible ... by repeating the same
search several times at different resolution levels: starting with the lowest
level (coarse granularity) and performing the search in a large envelope, and
ending with a very high resolution space (fine granularity) however, in a very
narrow envelope of search ... searching a nested multiresolutional structure
reduces search time."

:class:`NestedIndex` stores schemata under their finest situation cell and
under every coarser cell that contains it (scale ``2^k``: ``key // 2^k``).  A
search descends from the coarsest cell to the finest one that exists and
answers with the best usable schema of the deepest cell reached: the exact
situation when it is known, else the nearest coarser class of situations
("apply a recommended action to an entire class of situations", Sec. II-B(2)(b)).
Its cost grows with the number of scales, not with the number of stored
situations.  :class:`FlatIndex` answers the same question by a scan, for the
benchmark.
"""

from __future__ import annotations

__all__ = ["NestedIndex", "FlatIndex"]


class _Node:
    __slots__ = ("children", "leaf", "best", "dirty")

    def __init__(self) -> None:
        self.children: dict[tuple[int, ...], _Node] = {}
        self.leaf: list = []  # schemata of exactly this cell (finest scale only)
        self.best = None  # best usable schema in this cell (cached)
        self.dirty = False  # the cached best may have got worse


def _better(a, b) -> bool:
    return b is None or a.score > b.score


class NestedIndex:
    """Schemata by situation cell at ``scales`` nested resolutions (coarse to fine).

    A schema needs ``key`` (finest cell), ``usable`` (bool) and ``score``
    (float); call :meth:`touch` when its statistics change.

    Parameters
    ----------
    scales : int
        Number of nested resolutions; the coarsest cells are ``2^(scales-1)``
        finest cells wide in every dimension (``perception.scales``).
    min_depth : int
        Coarsest scale (0 = the coarsest) whose cells may answer a search
        (``perception.min_depth``).
    """

    def __init__(self, scales: int = 4, min_depth: int = 1):
        self.scales = scales
        self.min_depth = min_depth
        self.root = _Node()
        self.size = 0
        self._full: dict[tuple[int, ...], list[_Node]] = {}  # the whole path of each finest cell made

    def _path(self, key: tuple[int, ...]) -> list[tuple[int, ...]]:
        return [tuple([k >> s for k in key]) for s in range(self.scales - 1, -1, -1)]  # lists: faster than generators

    def _nodes(self, key: tuple[int, ...], create: bool) -> list[_Node]:
        """The nodes of ``key``'s cells, coarsest first: as far as they exist, or made (``create``)."""
        known = self._full.get(key)
        if known is not None:  # a cell's path is walked once (nodes are never removed)
            return known
        node, out = self.root, []
        for cell in self._path(key):
            child = node.children.get(cell)
            if child is None:
                if not create:
                    break
                child = node.children[cell] = _Node()
            out.append(child)
            node = child
        if len(out) == self.scales:
            self._full[key] = out
        return out

    def add(self, schema) -> None:
        nodes = self._nodes(schema.key, create=True)
        nodes[-1].leaf.append(schema)
        self.size += 1
        self.touch(schema, nodes)

    def remove(self, schema) -> None:
        nodes = self._nodes(schema.key, create=False)
        if len(nodes) == self.scales and schema in nodes[-1].leaf:
            nodes[-1].leaf.remove(schema)
            self.size -= 1
            for n in nodes:
                if n.best is schema:
                    n.dirty = True

    def touch(self, schema, nodes: list[_Node] | None = None) -> None:
        """Update the cached bests along the path of ``schema`` after its statistics changed."""
        for n in nodes or self._nodes(schema.key, create=False):
            if schema.usable and _better(schema, n.best):
                n.best = schema
            elif n.best is schema:
                n.dirty = True

    def exact(self, key: tuple[int, ...]) -> list:
        """Schemata stored under exactly this finest cell."""
        nodes = self._nodes(key, create=False)
        return list(nodes[-1].leaf) if len(nodes) == self.scales else []

    def search(self, key: tuple[int, ...]):
        """The best usable schema of the deepest cell on the way down, or None."""
        found = None
        for node in self._nodes(key, create=False)[self.min_depth :]:
            best = _clean(node)
            if best is not None:
                found = best
        return found


def _clean(node: _Node):
    """The node's best, recomputed from its children (or leaf) when it may have got worse."""
    if node.dirty:
        best = None
        for s in node.leaf:
            if s.usable and _better(s, best):
                best = s
        for child in node.children.values():
            b = _clean(child)
            if b is not None and _better(b, best):
                best = b
        node.best, node.dirty = best, False
    return node.best


class FlatIndex:
    """The same question answered by scanning every stored situation (for comparison).

    A search returns the best usable schema among the stored situations nearest
    to ``key`` (Chebyshev metric in finest cells).
    """

    def __init__(self) -> None:
        self.items: list = []

    def add(self, schema) -> None:
        self.items.append(schema)

    def search(self, key: tuple[int, ...]):
        best, best_d = None, None
        for s in self.items:
            if not s.usable:
                continue
            d = max(abs(a - b) for a, b in zip(s.key, key))
            if best_d is None or d < best_d or (d == best_d and s.score > best.score):
                best, best_d = s, d
        return best
