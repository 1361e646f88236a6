"""The typical actions of the situations: G[E], experience statistics over nested cells.

Sec. II-B(2)(b): "a generalized statement of experience is declared typical for a particular
situation".  For every situation cell at every nested scale (the cells of
:mod:`~astrobaby.controller.situations`), the experiences are summed per actuator channel and command
level; the decision reads the typical command of a situation from them (:meth:`TypicalActions.search`),
the attention how much each channel's command matters (:meth:`TypicalActions.relevance`).
"""

from __future__ import annotations

import numpy as np

from .explored import Explored, Grown

__all__ = ["TypicalActions"]


def _indices(levels) -> np.ndarray:
    """Command level indices as the kernels take them (from an array, a list, or any sequence)."""
    if type(levels) is np.ndarray and levels.dtype == np.int64:
        return levels
    return np.array(levels, dtype=np.int64)


_loaded = False


def _load_kernels() -> None:
    """Every compiled loop loaded (from its cache, or compiled) for the arguments the statistics give
    it, by a throwaway set of statistics, once per process: the learner's setup pays for it rather
    than its first steps, and what numba makes meanwhile (tens of thousands of objects) is made before
    the run's first step, where :meth:`Execution.run <astrobaby.cosim.execution.Execution.run>` keeps
    it out of the garbage collector's passes."""
    global _loaded
    if _loaded:
        return
    _loaded = True
    ta = TypicalActions(channels=2, levels=3, scales=2, min_depth=1, min_evidence=1)
    levels, random = np.array([0, 1], dtype=np.int64), np.array([True, False])
    for _ in range(2):  # a new cell, then one met: both paths of a learning step
        ta.learn((0, 0), levels, 0.5, random)
    ta.add((0, 0), levels, 0.5, 2)
    ta.search((0, 0), 0.0, [0])
    ta.relevance(explored=True)
    ta.relevance(depth=1)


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

    The statistics are arrays, a row per cell (row 0 the root, over every situation), updated and
    searched by compiled loops (:mod:`~astrobaby.controller.typical_kernels`).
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
        if first_scale >= scales:  # every cell's path holds a scale: the compiled loops index its finest
            raise ValueError(f"first_scale {first_scale} must be < scales ({scales})")
        from . import typical_kernels as kernels  # numba, imported by the learner only (not by `validate`)

        self._kernels = kernels
        self.first_scale = first_scale
        self.channels, self.levels = channels, levels
        self.scales, self.min_depth, self.min_evidence = scales, min_depth, min_evidence
        #: the cells' experiences per channel and level, and their summed Δgoodness (row 0: the root)
        self._cells = Grown(channels, levels, 2)
        self._cells.new()
        self._children: list[dict[tuple[int, ...], int]] = [{}]  # per row: its finer cells' rows
        self._root_sq = np.zeros((channels, levels))  # summed squares over every situation (:meth:`quiet`)
        self.cells = 0
        #: the rows of each finest cell met, coarsest first (a step's cell is met again and again:
        #: its path is walked once)
        self._nodes: dict[tuple[int, ...], np.ndarray] = {}
        #: the experiences whose command was the bootstrap's random signal, in the cells of the coarsest
        #: scale: what :meth:`relevance` reads with ``explored`` (``attention.explored``)
        self._explored = Explored(channels, levels, scales - 1, kernels)
        #: finest cells changed since :meth:`rows` last reported them (for the knowledge base)
        self.dirty: set[tuple[int, ...]] = set()
        #: per schema cell, the command levels a killed schema's rule named there, as (channels, levels)
        #: flags: a search from a finest cell within it no longer answers with them (:meth:`bar`)
        self._barred_mask: dict[tuple[int, ...], np.ndarray] = {}
        self._none_barred = np.zeros((channels, levels), dtype=bool)
        self.bar_scale = bar_scale  # the schema cells' nested scales above the finest (abduction.schema_scale)
        self._barred_of: dict[tuple[int, ...], np.ndarray] = {}  # ... by finest cell, as searched since the last bar
        self._wanted = {None: np.ones(channels, dtype=bool)}  # the channels a search answers, as flags
        self._best = np.full(channels, -1, dtype=np.int64)
        self._value = np.zeros(channels)
        self._need, self._significance = float(min_evidence), float(significance)
        _load_kernels()

    def _path(self, key: tuple[int, ...]) -> list[tuple[int, ...]]:
        return [tuple([k >> s for k in key]) for s in range(self.scales - 1 - self.first_scale, -1, -1)]

    def add(self, key: tuple[int, ...], levels, dgoodness: float, count: int = 1) -> None:
        """``count`` experiences of mean ``dgoodness``: in situation ``key`` the channels took
        command ``levels`` (indices)."""
        levels = _indices(levels)
        nodes = self._nodes.get(key)
        if nodes is None:  # a new cell: its levels checked before its rows are made
            nodes = self._made(self._checked(key, levels))
        cells = self._cells
        n, total = cells.grids
        gain, power = dgoodness * count, dgoodness * dgoodness * count
        made = self._kernels.add(n, total, self._root_sq, cells.counts, nodes, levels, float(count), gain, power)
        if made < 0:  # the compiled loop checked them and added nothing
            self._checked(key, levels)  # which names what is wrong with them
            raise IndexError(f"command levels {levels.tolist()} refused by the statistics")
        self.cells += made  # a new finest cell
        self.dirty.add(key)

    def explore(self, key: tuple[int, ...], levels, dgoodness: float, random) -> None:
        """An experience in situation ``key`` whose channels ``random`` (a mask) had the random signal."""
        levels = _indices(levels)
        e = self._explored
        row = e.row(key)
        if row is None:
            row = e.made(self._checked(key, levels))
        g = e.grown
        n, total, sq = g.grids
        random = random if type(random) is np.ndarray else np.array(random, dtype=bool)
        if not self._kernels.explore(n, total, sq, g.counts, row, levels, random, dgoodness, dgoodness * dgoodness):
            self._checked(key, levels)
            raise IndexError(f"random-signal mask of {len(random)} channels, not {self.channels}")
        e.changed(row)

    def learn(self, key: tuple[int, ...], levels: np.ndarray, dgoodness: float, random: np.ndarray) -> None:
        """:meth:`add` of one experience and :meth:`explore` of it (``levels`` an int64 array, ``random``
        a bool array): a learning step's two updates of a level, in one compiled call once both of
        ``key``'s rows exist."""
        nodes, row = self._nodes.get(key), self._explored.row(key)
        if nodes is None or row is None:  # a cell met for the first time: its rows made, its levels checked
            self.add(key, levels, dgoodness)
            self.explore(key, levels, dgoodness, random)
            return
        cells, g = self._cells, self._explored.grown
        n, total = cells.grids
        en, etotal, esq = g.grids
        made = self._kernels.learn(
            n, total, self._root_sq, cells.counts, nodes, levels, dgoodness, dgoodness * dgoodness,
            en, etotal, esq, g.counts, row, random,
        )  # fmt: skip
        if made < 0:  # the compiled loop checked them and added nothing
            self._checked(key, levels)
            raise IndexError(f"command levels {levels.tolist()} or a random-signal mask refused by the statistics")
        self.cells += made
        self.dirty.add(key)
        self._explored.changed(row)

    def _checked(self, key: tuple[int, ...], levels: np.ndarray) -> tuple[int, ...]:
        """``key``, once ``levels`` are command level indices of this grid (else IndexError: the compiled
        loops check no bounds, and refuse such levels without adding anything)."""
        values = levels.tolist()
        if len(values) != self.channels or values and not (min(values) >= 0 and max(values) < self.levels):
            raise IndexError(
                f"command levels {values}: one per channel ({self.channels}), each in 0..{self.levels - 1}"
            )
        return key

    def _made(self, key: tuple[int, ...]) -> np.ndarray:
        """The rows of ``key``'s cells, coarsest first, made where missing."""
        nodes = self._nodes.get(key)
        if nodes is None:
            rows, row = [], 0
            for cell in self._path(key):
                child = self._children[row].get(cell)
                if child is None:
                    child = self._children[row][cell] = self._cells.new()
                    self._children.append({})
                rows.append(child)
                row = child
            nodes = self._nodes[key] = np.array(rows, dtype=np.int64)
        return nodes

    def bar(self, cell: tuple[int, ...], levels) -> None:
        """A killed schema's rule is eliminated (the paper's case 3): a search from a situation in
        ``cell`` (a schema's cell, ``bar_scale`` nested scales coarser than the finest) no longer names
        these command levels (indices, per channel) typical, at any scale.  The experiences stay in
        the statistics: the pooled means, the relevance and the quiet command still count them."""
        indices = _indices(levels)
        self._checked(cell, indices)  # before anything is barred
        mask = self._barred_mask.setdefault(cell, np.zeros((self.channels, self.levels), dtype=bool))
        mask[np.arange(self.channels), indices] = True
        self._barred_of.clear()

    @property
    def barred(self) -> dict[tuple[int, ...], list[frozenset[int]]]:
        """Per schema cell, per channel: the command levels barred there (:meth:`bar`)."""
        return {
            cell: [frozenset(np.flatnonzero(row).tolist()) for row in mask] for cell, mask in self._barred_mask.items()
        }

    def statistics(self) -> dict[tuple[tuple[int, ...], ...], tuple[float, list, list]]:
        """Every cell's ``(count, n, total)``, by its path of cells from the root (``()``)."""
        cells = self._cells
        out, stack = {}, [((), 0)]
        while stack:
            path, row = stack.pop()
            out[path] = (float(cells.counts[row]), cells.grids[0][row].tolist(), cells.grids[1][row].tolist())
            stack.extend((path + (cell,), child) for cell, child in self._children[row].items())
        return out

    def rows(self, everything: bool = False) -> tuple[list[tuple[int, ...]], np.ndarray, np.ndarray]:
        """``(keys, n, total)`` of the finest cells changed since the last call (all of them with
        ``everything``), ``n`` and ``total`` of shape ``(cells, channels, levels)``: what :meth:`load`
        needs, cell by cell, to rebuild these statistics exactly."""
        if everything:
            keys, stack = [], [(0, 0)]
            while stack:
                row, depth = stack.pop()
                for cell, child in self._children[row].items():
                    if depth + 1 == self.scales - self.first_scale:
                        keys.append(cell)
                    else:
                        stack.append((child, depth + 1))
        else:
            keys = sorted(self.dirty)
        self.dirty = set()
        n, total = self._cells.grids
        nodes = self._nodes  # every cell reported was made (add, learn, load)
        finest = np.fromiter((nodes[k][-1] for k in keys), dtype=np.int64, count=len(keys))
        return keys, n[finest], total[finest]

    def explored_rows(
        self, everything: bool = False
    ) -> list[tuple[int, tuple[int, ...], np.ndarray, np.ndarray, np.ndarray, int]]:
        """``(row, cell, n, total, sq, count)`` of the explored cells changed since the last call (all of
        them with ``everything``), in the order they were met: what :meth:`load_explored` needs."""
        return self._explored.rows(everything)

    def load_explored(self, row: int, cell: tuple[int, ...], n: list, total: list, sq: list, count: int) -> None:
        """An explored cell's saved statistics (:meth:`explored_rows`), rows in order."""
        self._explored.load(row, cell, n, total, sq, count)

    def load(self, key: tuple[int, ...], n: list, total: list) -> None:
        """Add a finest cell's saved statistics (:meth:`rows`) back into every scale."""
        count = sum(n[0])
        n, total = np.asarray(n, dtype=float), np.asarray(total, dtype=float)
        cells = self._cells
        rows = self._made(key)
        cells.counts[0] += count
        cells.grids[0][0] += n
        cells.counts[rows] += count
        cells.grids[0][rows] += n
        cells.grids[1][rows] += total
        self.cells += 1

    def quiet_squares(self) -> list[list[float]]:
        """The summed squared Δgoodness per channel and level over every situation (:meth:`quiet`)."""
        return self._root_sq.tolist()

    def load_quiet_squares(self, sq: list[list[float]]) -> None:
        """:meth:`quiet_squares` of a knowledge base."""
        self._root_sq[:] = sq

    def quiet(self) -> np.ndarray:
        """Per channel: the command level that changed this goal's goodness least (the smallest mean
        squared Δgoodness over every situation), -1 while fewer than two levels have ``min_evidence``
        (the command of the channels no level commands, with ``decomposition.others`` ``quiet``)."""
        out = []
        for ns, sq in zip(self._cells.grids[0][0].tolist(), self._root_sq.tolist()):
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
            return self._explored.relevance(float(min_evidence))
        if depth < self.first_scale:
            raise ValueError(f"no statistics kept at depth {depth} (the first is {self.first_scale})")
        rows = [0]
        for _ in range(depth + 1 - self.first_scale):
            rows = [c for r in rows for c in self._children[r].values()]
        n, total = self._cells.grids
        return self._z(n[rows], total[rows], None, min_evidence)

    def _z(self, node_n: np.ndarray, node_total: np.ndarray, node_sq: np.ndarray | None, min_evidence: int):
        """:meth:`relevance` of statistics ``(cells, channels, levels)``: with ``node_sq`` each cell's
        variance measured, without it assumed (π/2)."""
        measured = node_sq is not None
        return self._kernels.relevance(
            node_n, node_total, node_sq if measured else node_n, measured, float(min_evidence)
        )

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
            rows, row = [], 0
            for cell in self._path(key):
                row = self._children[row].get(cell)
                if row is None:
                    break
                rows.append(row)
            nodes = np.array(rows, dtype=np.int64)
        barred = self._none_barred
        if self._barred_mask:
            barred = self._barred_of.get(key)
            if barred is None:
                shift = self.bar_scale
                cell = tuple([k >> shift for k in key]) if shift else key
                barred = self._barred_of[key] = self._barred_mask.get(cell, self._none_barred)
        asked = None if channels is None else tuple(channels)
        wanted = self._wanted.get(asked)
        if wanted is None:
            wanted = self._wanted[asked] = np.zeros(self.channels, dtype=bool)
            wanted[list(asked)] = True
        n, total = self._cells.grids
        best, value = self._best, self._value
        self._kernels.search(
            n,
            total,
            nodes,
            self.min_depth - self.first_scale,
            wanted,
            barred,
            self._need,
            self._significance,
            float(desired),
            best,
            value,
        )
        return best.tolist(), value.tolist()
