"""The typical actions of the situations: G[E], experience statistics over nested cells.

Sec. II-B(2)(b): "a generalized statement of experience is declared typical for a particular
situation".  For every situation cell at every nested scale (the cells of
:mod:`~astrobaby.controller.situations`), the experiences are summed per actuator channel and command
level; the decision reads the typical command of a situation from them (:meth:`TypicalActions.search`),
the attention how much each channel's command matters (:meth:`TypicalActions.relevance`).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["TypicalActions"]


def _indices(levels) -> list[int]:
    """Command level indices as a plain list (from an array, a list, or any sequence)."""
    if isinstance(levels, np.ndarray):
        return levels.tolist()
    return levels if type(levels) is list else [int(v) for v in levels]


class _StatsNode:
    __slots__ = ("children", "n", "total", "sq", "count")

    def __init__(self, channels: int, levels: int) -> None:
        self.children: dict[tuple[int, ...], _StatsNode] = {}
        # plain lists, not arrays: a handful of numbers per cell, updated every step
        self.n = [[0.0] * levels for _ in range(channels)]  # experiences per channel and level
        self.total = [[0.0] * levels for _ in range(channels)]  # their summed Δgoodness
        #: summed squares: at the root (TypicalActions.quiet) and in the explored cells (the relevance's
        #: variance); None elsewhere
        self.sq: list | None = None
        self.count = 0


class TypicalActions:
    """G[E] per situation: "a generalized statement of experience is declared
    typical for a particular situation" (Sec. II-B(2)(b)).

    For every situation cell, at every nested scale, the experiences are
    averaged per actuator channel and command level (equal weights); the typical
    command of a channel is the level with the best mean Δgoodness.  A search
    descends coarse to fine and answers each channel from the deepest cell that
    has ``min_evidence`` experiences of it -- the same nested search as
    :class:`NestedIndex`, its cost independent of how many situations are stored.
    The learner gives it ``perception.scales``, ``perception.min_depth``,
    ``decision.min_evidence`` and ``decision.significance``.

    ``first_scale``: the coarsest scale whose cells keep statistics (0: every scale).  A search reads
    the scales from ``min_depth`` on, and :meth:`relevance` over the situation cells the coarsest;
    the learner passes ``min_depth`` when its relevance reads the random signal's statistics, which
    are kept apart (``attention.explored``), so that no step updates cells nothing reads.
    """

    def __init__(
        self,
        channels: int,
        levels: int,
        scales: int,
        min_depth: int,
        min_evidence: int,
        significance: float = 0.0,
        bar_scale: int = 0,
        first_scale: int = 0,
    ):
        if not 0 <= first_scale <= min_depth:
            raise ValueError(f"first_scale {first_scale} must be in 0..min_depth ({min_depth})")
        self.first_scale = first_scale
        self.channels, self.levels = channels, levels
        self.significance = significance
        self.scales, self.min_depth, self.min_evidence = scales, min_depth, min_evidence
        self.root = _StatsNode(channels, levels)
        self.root.sq = [[0.0] * levels for _ in range(channels)]
        self.cells = 0
        #: the nodes of each finest cell met, coarsest first (a step's cell is met again and again:
        #: its path is walked once)
        self._nodes: dict[tuple[int, ...], list[_StatsNode]] = {}
        #: the explored statistics of each finest cell's coarsest cell, and its row in the arrays
        #: :meth:`relevance` reads (kept up to date for the rows changed since it last read them)
        self._explored_of: dict[tuple[int, ...], tuple[_StatsNode, int]] = {}
        self._explored_rows: list[_StatsNode] = []
        self._explored_row: dict[tuple[int, ...], int] = {}
        self._explored_changed: set[int] = set()
        self._explored_unsaved: set[int] = set()  # ... and since :meth:`explored_rows` reported them
        self._explored_arrays = tuple(np.zeros((0, channels, levels)) for _ in range(3))  # n, total, sq
        #: the experiences whose command was the bootstrap's random signal, per channel, in the cells of
        #: the coarsest scale: what :meth:`relevance` reads with ``explored`` (``attention.explored``;
        #: the policy's own choices say which commands it preferred where, not what a command does)
        self.explored: dict[tuple[int, ...], _StatsNode] = {}
        #: finest cells changed since :meth:`rows` last reported them (for the knowledge base)
        self.dirty: set[tuple[int, ...]] = set()
        #: per schema cell, per channel: the command levels a killed schema's rule named there, which a
        #: search from a finest cell within it no longer answers with (:meth:`bar`)
        self.barred: dict[tuple[int, ...], list[frozenset[int]]] = {}
        self.bar_scale = bar_scale  # the schema cells' nested scales above the finest (abduction.schema_scale)
        self._none_barred = [frozenset()] * channels

    def _path(self, key: tuple[int, ...]) -> list[tuple[int, ...]]:
        return [tuple([k >> s for k in key]) for s in range(self.scales - 1 - self.first_scale, -1, -1)]

    def add(self, key: tuple[int, ...], levels, dgoodness: float, count: int = 1) -> None:
        """``count`` experiences of mean ``dgoodness``: in situation ``key`` the channels took
        command ``levels`` (indices)."""
        levels = _indices(levels)
        pairs = list(enumerate(levels))
        gain, power = dgoodness * count, dgoodness * dgoodness * count
        node = self.root
        node.count += count
        n, sq = node.n, node.sq
        for ch, lv in pairs:
            n[ch][lv] += count
            sq[ch][lv] += power
        for node in self._made(key):  # coarsest first
            node.count += count
            n, total = node.n, node.total
            for ch, lv in pairs:
                n[ch][lv] += count
                total[ch][lv] += gain
        if node.count == count:  # a new finest cell
            self.cells += 1
        self.dirty.add(key)

    def explore(self, key: tuple[int, ...], levels, dgoodness: float, random) -> None:
        """An experience in situation ``key`` whose channels ``random`` (a mask) had the random signal."""
        known = self._explored_of.get(key)
        if known is None:
            shift = self.scales - 1
            cell = tuple([k >> shift for k in key])
            node = self.explored.get(cell)
            if node is None:
                node = self.explored[cell] = _StatsNode(self.channels, self.levels)
                node.sq = [[0.0] * self.levels for _ in range(self.channels)]
                self._explored_row[cell] = len(self._explored_rows)
                self._explored_rows.append(node)
            known = self._explored_of[key] = (node, self._explored_row[cell])
        node, row = known
        self._explored_changed.add(row)
        self._explored_unsaved.add(row)
        node.count += 1
        n, total, sq = node.n, node.total, node.sq
        power = dgoodness * dgoodness
        levels = _indices(levels)
        for ch, (lv, r) in enumerate(zip(levels, random.tolist() if isinstance(random, np.ndarray) else random)):
            if r:
                n[ch][lv] += 1
                total[ch][lv] += dgoodness
                sq[ch][lv] += power

    def _made(self, key: tuple[int, ...]) -> list[_StatsNode]:
        """The nodes of ``key``'s cells, coarsest first, made where missing."""
        nodes = self._nodes.get(key)
        if nodes is None:
            nodes, node = [], self.root
            for cell in self._path(key):
                child = node.children.get(cell)
                if child is None:
                    child = node.children[cell] = _StatsNode(self.channels, self.levels)
                nodes.append(child)
                node = child
            self._nodes[key] = nodes
        return nodes

    def bar(self, cell: tuple[int, ...], levels) -> None:
        """A killed schema's rule is eliminated (the paper's case 3): a search from a situation in
        ``cell`` (a schema's cell, ``bar_scale`` nested scales coarser than the finest) no longer names
        these command levels (indices, per channel) typical, at any scale.  The experiences stay in
        the statistics: the pooled means, the relevance and the quiet command still count them."""
        barred = self.barred.get(cell, self._none_barred)
        self.barred[cell] = [b | {lv} for b, lv in zip(barred, _indices(levels))]

    def rows(self, everything: bool = False) -> list[tuple[tuple[int, ...], list, list]]:
        """``(key, n, total)`` of the finest cells changed since the last call (all of them with
        ``everything``): what :meth:`load` needs to rebuild these statistics exactly."""
        if everything:
            keys, stack = [], [(self.root, 0)]
            while stack:
                node, depth = stack.pop()
                for cell, child in node.children.items():
                    if depth + 1 == self.scales - self.first_scale:
                        keys.append(cell)
                    else:
                        stack.append((child, depth + 1))
        else:
            keys = sorted(self.dirty)
        self.dirty = set()
        nodes = [self._made(k)[-1] for k in keys]
        return [(k, node.n, node.total) for k, node in zip(keys, nodes)]

    def explored_rows(self, everything: bool = False) -> list[tuple[int, tuple[int, ...], list, list, list, int]]:
        """``(row, cell, n, total, sq, count)`` of the explored cells changed since the last call (all of
        them with ``everything``), in the order they were met: what :meth:`load_explored` needs."""
        rows = range(len(self._explored_rows)) if everything else sorted(self._explored_unsaved)
        self._explored_unsaved = set()
        cells = list(self.explored)
        nodes = self._explored_rows
        return [(i, cells[i], nodes[i].n, nodes[i].total, nodes[i].sq, nodes[i].count) for i in rows]

    def load_explored(self, row: int, cell: tuple[int, ...], n: list, total: list, sq: list, count: int) -> None:
        """An explored cell's saved statistics (:meth:`explored_rows`), rows in order."""
        if row != len(self._explored_rows):
            raise ValueError(f"explored cell {row} out of order (expected {len(self._explored_rows)})")
        node = self.explored[cell] = _StatsNode(self.channels, self.levels)
        node.n, node.total, node.sq, node.count = n, total, sq, count
        self._explored_row[cell] = row
        self._explored_rows.append(node)

    def load(self, key: tuple[int, ...], n: list, total: list) -> None:
        """Add a finest cell's saved statistics (:meth:`rows`) back into every scale."""
        count = sum(n[0])
        pairs = [(ch, lv) for ch in range(self.channels) for lv in range(self.levels)]
        self.root.count += count
        for ch, lv in pairs:
            self.root.n[ch][lv] += n[ch][lv]
        for node in self._made(key):
            node.count += count
            for ch, lv in pairs:
                node.n[ch][lv] += n[ch][lv]
                node.total[ch][lv] += total[ch][lv]
        self.cells += 1

    def quiet(self) -> np.ndarray:
        """Per channel: the command level that changed this goal's goodness least (the smallest mean
        squared Δgoodness over every situation), -1 while fewer than two levels have ``min_evidence``
        (the command of the channels no level commands, with ``decomposition.others`` ``quiet``)."""
        out = []
        for ns, sq in zip(self.root.n, self.root.sq):
            known = [(sq[lv] / n, lv) for lv, n in enumerate(ns) if n >= self.min_evidence]
            out.append(min(known)[1] if len(known) >= 2 else -1)
        return np.array(out)

    def relevance(self, depth: int = 0, min_evidence: int = 3, explored: bool = False) -> np.ndarray:
        """Per channel: how much its command explains Δgoodness, over the cells at ``depth``
        (with ``explored``: over the coarsest cells, from the random signal's experiences only).

        In each cell the per-level means are compared with the cell's mean: the weighted sum of
        squares over the variance of one Δgoodness, summed over the cells, is χ² with one degree of
        freedom per compared level beyond the first when the command does not matter; the result is
        its z-score.  With ``explored`` the variance is each cell's own, measured (the spread of the
        channel's Δgoodness about its levels' means there: a one-way analysis of variance per cell),
        so that a cell where everything moves a lot -- a pose where the other channels' effects are
        large and change sign -- weighs no more than its evidence; without, it is assumed: π/2,
        that of a normal variable whose mean magnitude is 1 (Δgoodness is in units of its mean
        magnitude).
        """
        if explored:
            return self._z(*self._explored_stats(), min_evidence)
        if depth < self.first_scale:
            raise ValueError(f"no statistics kept at depth {depth} (the first is {self.first_scale})")
        nodes = [self.root]
        for _ in range(depth + 1 - self.first_scale):
            nodes = [c for n in nodes for c in n.children.values()]
        node_n = np.array([node.n for node in nodes], dtype=float).reshape(-1, self.channels, self.levels)
        node_total = np.array([node.total for node in nodes], dtype=float).reshape(node_n.shape)
        return self._z(node_n, node_total, None, min_evidence)

    def _z(self, node_n: np.ndarray, node_total: np.ndarray, node_sq: np.ndarray | None, min_evidence: int):
        """:meth:`relevance` of statistics ``(cells, channels, levels)``: with ``node_sq`` each cell's
        variance measured, without it assumed (π/2)."""
        chi2, df = np.zeros(self.channels), np.zeros(self.channels)
        if not len(node_n):
            return chi2
        ok = node_n >= min_evidence
        n = np.where(ok, node_n, 0.0)
        tot = np.where(ok, node_total, 0.0)
        ns, compared = n.sum(axis=2), ok.sum(axis=2)
        mean0 = tot.sum(axis=2) / np.maximum(ns, 1)
        mean = tot / np.maximum(n, 1)
        counted = compared >= 2
        if node_sq is None:
            variance = np.pi / 2
        else:  # the squares about each level's mean, over their degrees of freedom
            within = np.where(ok, node_sq, 0.0).sum(axis=2) - (tot * mean).sum(axis=2)
            dof = ns - compared
            variance = within / np.maximum(dof, 1)
            counted &= (dof > 0) & (variance > 0)
            variance = np.where(counted, variance, 1.0)
        between = (n * (mean - mean0[:, :, None]) ** 2).sum(axis=2)
        terms = np.where(counted, between / variance, 0.0)
        # summed cell by cell, in order, as a running total from zero (accumulate is sequential)
        chi2 = np.add.accumulate(np.concatenate([chi2[None, :], terms]), axis=0)[-1]
        df = np.where(counted, compared - 1, 0).sum(axis=0).astype(float)
        return (chi2 - df) / np.sqrt(2 * np.maximum(df, 1))

    def _explored_stats(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The explored cells' ``n``, ``total`` and ``sq`` as arrays (cells in the order met, channels,
        levels): the cells met since the last call appended, the changed ones copied in."""
        arrays = self._explored_arrays
        rows, changed, known = self._explored_rows, self._explored_changed, len(arrays[0])
        fields = ("n", "total", "sq")
        if len(rows) > known:
            new = rows[known:]
            shape = (len(new), self.channels, self.levels)
            arrays = tuple(
                np.concatenate([a, np.array([getattr(r, f) for r in new], dtype=float).reshape(shape)])
                for a, f in zip(arrays, fields)
            )
        for i in changed:
            if i < known:
                for a, f in zip(arrays, fields):
                    a[i] = getattr(rows[i], f)
        changed.clear()
        self._explored_arrays = arrays
        return arrays

    def search(
        self, key: tuple[int, ...], desired: float, channels: list[int] | None = None
    ) -> tuple[list[int], list[float]]:
        """Per channel: the typical level index (-1: none known) and its mean Δgoodness.

        The deepest cell on the way down that knows a channel answers for it, with a level other than
        those a killed schema barred in ``key`` (:meth:`bar`).  ``channels``: the channels to answer
        (None: all); the others are left at -1 (each channel's answer is its own).
        """
        nodes = self._nodes.get(key)
        if nodes is None:  # a cell not met yet: the part of its path that exists
            nodes, node = [], self.root
            for cell in self._path(key):
                node = node.children.get(cell)
                if node is None:
                    break
                nodes.append(node)
        best = [-1] * self.channels
        value = [-math.inf] * self.channels
        missing = range(self.channels) if channels is None else channels
        need, sig = self.min_evidence, self.significance
        barred = self._none_barred
        if self.barred:
            shift = self.bar_scale
            barred = self.barred.get(tuple([k >> shift for k in key]) if shift else key, barred)
        for node in reversed(nodes[self.min_depth - self.first_scale :]):
            still = []
            node_n, node_total = node.n, node.total
            for ch in missing:
                ns, ts, out = node_n[ch], node_total[ch], barred[ch]
                top, top_value, compared, lv = -1, -math.inf, 0, -1
                for n, t in zip(ns, ts):
                    lv += 1
                    if n >= need and lv not in out:
                        compared += 1
                        m = t / n
                        if m > top_value:
                            top, top_value = lv, m
                # with `significance`, the command must matter here: beat the channel's pooled mean by
                # more than `significance` standard errors (``decision.significance``; Δgoodness is in
                # units of its own typical size)
                if (
                    compared >= 2
                    and top_value > desired
                    and (sig <= 0 or top_value - sum(ts) / max(sum(ns), 1) > sig / math.sqrt(max(ns[top], 1)))
                ):
                    best[ch], value[ch] = top, top_value
                else:
                    still.append(ch)
            missing = still
            if not missing:
                break
        return best, value
