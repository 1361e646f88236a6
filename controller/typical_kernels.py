"""The typical-action statistics' loops, compiled (numba): a step's update, the search, the relevance.

:class:`~astrobaby.controller.typical.TypicalActions` keeps its statistics in arrays of shape
``(cells, channels, levels)``; these walk a cell's path of nested cells through them.  Each does the
same IEEE double operations in the same order as the plain Python and NumPy it replaced (numba
compiles without ``fastmath``; the relevance sums a cell's levels as NumPy's reductions do), so a run
gives the same numbers to the last bit.  A search's loop takes about 2 µs where the Python took 13
(benchmarks/README.md, closed loop).  Compiled on first use and cached beside this file (``cache``);
imported by :class:`~astrobaby.controller.typical.TypicalActions` when it is made, so that commands
that only read a scenario do not load numba.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["add", "explore", "learn", "relevance", "relevance_terms", "relevance_total", "search"]


@njit(cache=True)
def add(n, total, root_sq, counts, path, levels, count, gain, power):
    """``count`` experiences, their summed Δgoodness ``gain`` and squares ``power``, of command
    ``levels`` (per channel): into the root (cell 0: ``n`` and ``root_sq``) and the cells of ``path``
    (``n`` and ``total``).  1 when the finest of them is new, else 0; -1, and nothing added, unless
    ``levels`` hold one of the grid's levels per channel (no bounds are checked in compiled code)."""
    channels = levels.shape[0]
    if not _known(levels, n):
        return -1
    counts[0] += count
    for ch in range(channels):
        lv = levels[ch]
        n[0, ch, lv] += count
        root_sq[ch, lv] += power
    for i in range(path.shape[0]):
        cell = path[i]
        counts[cell] += count
        for ch in range(channels):
            lv = levels[ch]
            n[cell, ch, lv] += count
            total[cell, ch, lv] += gain
    return 1 if counts[path[path.shape[0] - 1]] == count else 0


@njit(cache=True)
def explore(n, total, sq, counts, row, levels, random, dgoodness, power):
    """An experience in explored cell ``row``: for the channels ``random`` marks, of command ``levels``;
    False, and nothing added, unless ``levels`` hold one of the grid's levels per channel (and
    ``random`` a mark per channel)."""
    if not _known(levels, n) or random.shape[0] != levels.shape[0]:
        return False
    counts[row] += 1
    for ch in range(levels.shape[0]):
        if random[ch]:
            lv = levels[ch]
            n[row, ch, lv] += 1.0
            total[row, ch, lv] += dgoodness
            sq[row, ch, lv] += power
    return True


@njit(cache=True)
def learn(n, total, root_sq, counts, path, levels, dgoodness, power, en, etotal, esq, ecounts, row, random):
    """One experience of Δgoodness ``dgoodness`` (``power`` its square): :func:`add` of it (a count of
    one) into the cells of ``path``, then :func:`explore` into explored cell ``row`` (statistics ``en``,
    ``etotal``, ``esq``, ``ecounts``) -- one call for the two a learning step makes at each level.  As
    :func:`add`, 1 when the finest cell is new, else 0; -1, and nothing added to either, unless
    ``levels`` hold one of the grid's levels per channel and ``random`` a mark per channel."""
    if not _known(levels, n) or not _known(levels, en) or random.shape[0] != levels.shape[0]:
        return -1
    made = add(n, total, root_sq, counts, path, levels, 1.0, dgoodness * 1.0, power * 1.0)
    explore(en, etotal, esq, ecounts, row, levels, random, dgoodness, power)
    return made


@njit(cache=True)
def _known(levels, n):
    """``levels`` hold one level index per channel of statistics ``n`` (cells, channels, levels)."""
    if levels.shape[0] != n.shape[1]:
        return False
    count = n.shape[2]
    for lv in levels:
        if lv < 0 or lv >= count:
            return False
    return True


@njit(cache=True)
def search(n, total, path, start, wanted, barred, need, significance, desired, best, value):
    """For each channel flagged in ``wanted``, from the deepest cell of ``path[start:]`` that knows
    it: the level with the best mean Δgoodness among those with ``need`` experiences and not
    ``barred``, if at least two are compared, it beats ``desired`` and (``significance`` > 0) the
    channel's pooled mean there by ``significance`` standard errors.  Into ``best`` (-1: none) and
    ``value``."""
    left = 0
    for ch in range(best.shape[0]):
        best[ch] = -1
        value[ch] = -math.inf
        left += wanted[ch]
    levels = n.shape[2]
    for i in range(path.shape[0] - 1, start - 1, -1):
        cell = path[i]
        for ch in range(best.shape[0]):
            if not wanted[ch] or best[ch] >= 0:
                continue
            top, top_value, compared = -1, -math.inf, 0
            ns, ts = 0.0, 0.0
            for lv in range(levels):
                k = n[cell, ch, lv]
                t = total[cell, ch, lv]
                ns += k
                ts += t
                if k >= need and not barred[ch, lv]:
                    compared += 1
                    m = t / k
                    if m > top_value:
                        top, top_value = lv, m
            if (
                compared >= 2
                and top_value > desired
                and (
                    significance <= 0
                    or top_value - ts / max(ns, 1.0) > significance / math.sqrt(max(n[cell, ch, top], 1.0))
                )
            ):
                best[ch], value[ch] = top, top_value
                left -= 1
        if left == 0:
            break


@njit(cache=True)
def _block(a, lo, n):
    """NumPy's pairwise sum of ``a[lo:lo + n]``, ``n`` at most 128 (``pairwise_sum`` in NumPy's
    ``loops_utils.h.src``): in order below 8 values, else eight running sums, then the rest in order."""
    if n < 8:
        res = 0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - n % 8:
        r0 += a[lo + i]
        r1 += a[lo + i + 1]
        r2 += a[lo + i + 2]
        r3 += a[lo + i + 3]
        r4 += a[lo + i + 4]
        r5 += a[lo + i + 5]
        r6 += a[lo + i + 6]
        r7 += a[lo + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@njit(cache=True)
def _pairwise(a, lo, n):
    """NumPy's pairwise sum of ``a[lo:lo + n]``: above 128 values the sum of its halves (the first a
    multiple of 8), each summed so -- NumPy's recursion, walked here with a stack (numba's cache does
    not keep recursive functions)."""
    if n <= 128:
        return _block(a, lo, n)
    los, ns, states = np.empty(64, np.int64), np.empty(64, np.int64), np.empty(64, np.int64)
    values = np.empty(64)
    los[0], ns[0], states[0] = lo, n, 0
    top, count = 1, 0
    while top:
        lo, n, state = los[top - 1], ns[top - 1], states[top - 1]
        if n <= 128:
            top -= 1
            values[count] = _block(a, lo, n)
            count += 1
            continue
        half = n // 2
        half -= half % 8
        if state == 2:  # both halves summed: combine them
            top -= 1
            values[count - 2] = values[count - 2] + values[count - 1]
            count -= 1
            continue
        states[top - 1] = state + 1
        los[top], ns[top], states[top] = (lo, half, 0) if state == 0 else (lo + half, n - half, 0)
        top += 1
    return values[0]


@njit(cache=True)
def _sum(a):
    """A reduction's sum as NumPy gives it: from zero, plus the pairwise sum of the values."""
    return 0.0 + _pairwise(a, 0, a.shape[0])


@njit(cache=True)
def relevance(node_n, node_total, node_sq, measured, min_evidence):
    """:meth:`~astrobaby.controller.typical.TypicalActions.relevance` of statistics ``(cells, channels,
    levels)``: per channel the z-score of the χ² summed over the cells, each cell's variance measured
    from ``node_sq`` (``measured``) or assumed π/2 (:func:`relevance_terms` of every cell, then
    :func:`relevance_total`)."""
    cells, channels, _ = node_n.shape
    chi2 = np.zeros((cells, channels))
    df = np.zeros((cells, channels), dtype=np.int64)
    relevance_terms(node_n, node_total, node_sq, measured, min_evidence, np.arange(cells), chi2, df)
    return relevance_total(chi2, df, cells)


@njit(cache=True)
def relevance_terms(node_n, node_total, node_sq, measured, min_evidence, rows, chi2, df):
    """Each cell of ``rows``' term of the χ² per channel, into ``chi2[row]``, and its degrees of freedom,
    into ``df[row]`` (0 and 0 where the cell does not count): a cell's terms depend on its own
    statistics only, so that a cell unchanged keeps them.  The sums over a cell's levels are NumPy's
    (``_sum``)."""
    _, channels, levels = node_n.shape
    n, t, sq = np.empty(levels), np.empty(levels), np.empty(levels)
    products, between = np.empty(levels), np.empty(levels)
    for r in rows:
        for c in range(channels):
            compared = 0
            for lv in range(levels):
                ok = node_n[r, c, lv] >= min_evidence
                compared += ok
                n[lv] = node_n[r, c, lv] if ok else 0.0
                t[lv] = node_total[r, c, lv] if ok else 0.0
                sq[lv] = node_sq[r, c, lv] if ok else 0.0
                products[lv] = t[lv] * (t[lv] / max(n[lv], 1.0))
            ns = _sum(n)
            mean0 = _sum(t) / max(ns, 1.0)
            counted = compared >= 2
            variance = math.pi / 2
            if measured:
                dof = ns - compared
                variance = (_sum(sq) - _sum(products)) / max(dof, 1.0)
                counted = counted and dof > 0 and variance > 0
                if not counted:
                    variance = 1.0
            for lv in range(levels):
                d = t[lv] / max(n[lv], 1.0) - mean0
                between[lv] = n[lv] * (d * d)
            chi2[r, c] = _sum(between) / variance if counted else 0.0
            df[r, c] = compared - 1 if counted else 0


@njit(cache=True)
def relevance_total(chi2, df, cells):
    """The z-score per channel of the terms of the first ``cells`` cells (:func:`relevance_terms`):
    their χ² summed as a running total from zero, in the cells' order (as ``np.add.accumulate``)."""
    channels = chi2.shape[1]
    total = np.zeros(channels)
    dof = np.zeros(channels, dtype=np.int64)
    for r in range(cells):
        for c in range(channels):
            total[c] += chi2[r, c]
            dof[c] += df[r, c]
    out = np.empty(channels)
    for c in range(channels):
        out[c] = (total[c] - dof[c]) / math.sqrt(2 * max(float(dof[c]), 1.0))
    return out
