"""The random signal's statistics: the experiences whose command was the bootstrap's, per coarse cell.

With ``attention.explored`` the attention's relevance (:meth:`TypicalActions.relevance
<astrobaby.controller.typical.TypicalActions.relevance>`) reads these: the policy's own choices say
which commands it preferred where, not what a command does.  Per channel and command level, in each
cell of the coarsest scale: the count, the summed Δgoodness and the summed squares, a row per cell in
the order met.  Updated by :class:`~astrobaby.controller.typical.TypicalActions` (its compiled loops
write the arrays); the relevance's terms are kept per cell from one call to the next.
"""

from __future__ import annotations

import numpy as np

__all__ = ["Explored", "Grown"]


class Grown:
    """Arrays of shape ``(rows, channels, levels)`` (and ``(rows,)``) that grow by doubling: the
    statistics of the cells met, a row each, in the order met."""

    def __init__(self, channels: int, levels: int, grids: int, counts=float) -> None:
        self.grids = [np.zeros((16, channels, levels)) for _ in range(grids)]
        self.counts = np.zeros(16, dtype=counts)  # experiences per cell
        self.rows = 0

    def new(self) -> int:
        """The next row (zeros)."""
        row = self.rows
        if row == len(self.counts):
            self.grids = [np.concatenate([g, np.zeros_like(g)]) for g in self.grids]
            self.counts = np.concatenate([self.counts, np.zeros_like(self.counts)])
        self.rows += 1
        return row


class Explored:
    """The random signal's statistics of one level: ``grown`` (n, total and summed squares per cell,
    channel and level; the count per cell), the cell of each row, the row of each finest cell met.

    ``shift``: the nested scales from the finest cell to its coarsest (``scales - 1``); ``kernels``:
    :mod:`~astrobaby.controller.typical_kernels`.
    """

    def __init__(self, channels: int, levels: int, shift: int, kernels) -> None:
        self.grown = Grown(channels, levels, 3, counts=np.int64)
        self.channels, self.shift, self._kernels = channels, shift, kernels
        self._row: dict[tuple[int, ...], int] = {}  # by coarse cell
        self.cells: list[tuple[int, ...]] = []  # by row
        self._of: dict[tuple[int, ...], int] = {}  # by finest cell
        self._unsaved: set[int] = set()  # rows changed since :meth:`rows` reported them
        #: each row's terms of the relevance (χ² and degrees of freedom per channel), kept from one call
        #: to the next (a cell's terms depend on its own statistics), for one ``min_evidence``; and the rows
        #: changed since they were computed
        self._terms: tuple[float, np.ndarray, np.ndarray] | None = None
        self._stale: set[int] = set()

    def row(self, key: tuple[int, ...]) -> int | None:
        """The row of finest cell ``key``'s coarse cell, None until met."""
        return self._of.get(key)

    def made(self, key: tuple[int, ...]) -> int:
        """The row of finest cell ``key``'s coarse cell, made where missing."""
        row = self._of.get(key)
        if row is None:
            cell = tuple([k >> self.shift for k in key])
            row = self._row.get(cell)
            if row is None:
                row = self._row[cell] = self.grown.new()
                self.cells.append(cell)
            self._of[key] = row
        return row

    def changed(self, row: int) -> None:
        """Row ``row`` was written (for the knowledge base, and the relevance's terms)."""
        self._unsaved.add(row)
        self._stale.add(row)

    def rows(
        self, everything: bool = False
    ) -> list[tuple[int, tuple[int, ...], np.ndarray, np.ndarray, np.ndarray, int]]:
        """``(row, cell, n, total, sq, count)`` of the cells changed since the last call (all of them with
        ``everything``), in the order they were met: what :meth:`load` needs."""
        g = self.grown
        rows = range(g.rows) if everything else sorted(self._unsaved)
        self._unsaved = set()
        n, total, sq = (grid[rows] for grid in g.grids)
        cells, counts = self.cells, g.counts[rows].tolist()
        return [(i, cells[i], *grids, count) for i, grids, count in zip(rows, zip(n, total, sq), counts)]

    def load(self, row: int, cell: tuple[int, ...], n: list, total: list, sq: list, count: int) -> None:
        """A cell's saved statistics (:meth:`rows`), rows in order."""
        g = self.grown
        if row != g.rows:
            raise ValueError(f"explored cell {row} out of order (expected {g.rows})")
        g.new()
        for grid, values in zip(g.grids, (n, total, sq)):
            grid[row] = values
        g.counts[row] = count
        self._stale.add(row)
        self._row[cell] = row
        self.cells.append(cell)

    def relevance(self, min_evidence: float) -> np.ndarray:
        """The relevance over these cells, each cell's variance measured (:meth:`TypicalActions.relevance
        <astrobaby.controller.typical.TypicalActions.relevance>`): the terms of the cells unchanged since
        the last call kept -- the same numbers as computing them all, each term being its cell's own,
        summed in the cells' order."""
        g = self.grown
        n, total, sq = g.grids
        terms = self._terms
        if terms is None or terms[0] != min_evidence or len(terms[1]) < len(n):
            shape = (len(n), self.channels)
            terms = self._terms = (min_evidence, np.zeros(shape), np.zeros(shape, dtype=np.int64))
            self._stale = set(range(g.rows))
        if self._stale:
            rows = np.fromiter(self._stale, dtype=np.int64, count=len(self._stale))
            self._kernels.relevance_terms(n, total, sq, True, min_evidence, rows, terms[1], terms[2])
            self._stale = set()
        return self._kernels.relevance_total(terms[1], terms[2], g.rows)
