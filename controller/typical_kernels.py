"""The typical-action statistics' loops, compiled (numba): a step's update and search.

:class:`~astrobaby.controller.typical.TypicalActions` keeps its statistics in arrays of shape
``(cells, channels, levels)``; these walk a cell's path of nested cells through them.  Each is the
plain loop it replaces, in the same order of the same IEEE double operations (numba compiles without
``fastmath``), so a run gives the same numbers to the last bit as the Python it replaced; they run
about ten times faster, which is most of what the learner spends on its statistics each step
(benchmarks/closed_loop.py).  Compiled on first use, and cached beside this file (``cache``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["add", "explore", "relevance", "search"]


@njit(cache=True)
def add(n, total, root_sq, counts, path, levels, count, gain, power):
    """``count`` experiences, their summed Δgoodness ``gain`` and squares ``power``, of command
    ``levels`` (per channel): into the root (cell 0: ``n`` and ``root_sq``) and the cells of ``path``
    (``n`` and ``total``); True when the finest of them is new."""
    channels = levels.shape[0]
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
    return counts[path[path.shape[0] - 1]] == count


@njit(cache=True)
def explore(n, total, sq, counts, row, levels, random, dgoodness, power):
    """An experience in explored cell ``row``: for the channels ``random`` marks, of command ``levels``."""
    counts[row] += 1
    for ch in range(levels.shape[0]):
        if random[ch]:
            lv = levels[ch]
            n[row, ch, lv] += 1.0
            total[row, ch, lv] += dgoodness
            sq[row, ch, lv] += power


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
def relevance(node_n, node_total, node_sq, measured, min_evidence):
    """:meth:`~astrobaby.controller.typical.TypicalActions.relevance` of statistics ``(cells, channels,
    levels)``: per channel the z-score of the χ² summed over the cells, each cell's variance measured
    from ``node_sq`` (``measured``) or assumed π/2.  Every sum runs in the order NumPy's reductions of
    fewer than eight values run (from zero, one value after the other)."""
    cells, channels, levels = node_n.shape
    chi2 = np.zeros(channels)
    df = np.zeros(channels, dtype=np.int64)
    if cells == 0:
        return chi2
    for r in range(cells):
        for c in range(channels):
            ns, tots, squares, products, compared = 0.0, 0.0, 0.0, 0.0, 0
            for lv in range(levels):
                if node_n[r, c, lv] >= min_evidence:
                    compared += 1
                    ns += node_n[r, c, lv]
                    tots += node_total[r, c, lv]
                    if measured:
                        squares += node_sq[r, c, lv]
                        products += node_total[r, c, lv] * (node_total[r, c, lv] / max(node_n[r, c, lv], 1.0))
                else:
                    ns += 0.0
                    tots += 0.0
                    squares += 0.0
                    products += 0.0
            mean0 = tots / max(ns, 1.0)
            counted = compared >= 2
            variance = math.pi / 2
            if measured:
                dof = ns - compared
                variance = (squares - products) / max(dof, 1.0)
                counted = counted and dof > 0 and variance > 0
                if not counted:
                    variance = 1.0
            between = 0.0
            for lv in range(levels):
                k = node_n[r, c, lv] if node_n[r, c, lv] >= min_evidence else 0.0
                t = node_total[r, c, lv] if node_n[r, c, lv] >= min_evidence else 0.0
                d = t / max(k, 1.0) - mean0
                between += k * (d * d)
            chi2[c] += between / variance if counted else 0.0
            if counted:
                df[c] += compared - 1
    out = np.empty(channels)
    for c in range(channels):
        out[c] = (chi2[c] - df[c]) / math.sqrt(2 * max(float(df[c]), 1.0))
    return out
