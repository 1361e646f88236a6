"""The compiled statistics give the numbers of the formulas they compile, to the last bit.

The typical actions' loops run compiled (controller/typical_kernels.py) so that a run's episodes are
those of the plain code they replaced, byte for byte.  The relevance is the one whose arithmetic is
long enough to go wrong quietly: here it is checked against its formula written in NumPy, whose sums
over a cell's levels are pairwise from eight values on.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from astrobaby.controller.typical import TypicalActions


def relevance_formula(node_n, node_total, node_sq, min_evidence):
    """TypicalActions.relevance's z-score, in NumPy: per cell, the levels with ``min_evidence``
    compared with the cell's mean (χ² over an assumed variance π/2, or each cell's measured one)."""
    channels = node_n.shape[1]
    if not len(node_n):
        return np.zeros(channels)
    ok = node_n >= min_evidence
    n, tot = np.where(ok, node_n, 0.0), np.where(ok, node_total, 0.0)
    ns, compared = n.sum(axis=2), ok.sum(axis=2)
    mean0, mean = tot.sum(axis=2) / np.maximum(ns, 1), tot / np.maximum(n, 1)
    counted = compared >= 2
    if node_sq is None:
        variance = np.pi / 2
    else:
        within = np.where(ok, node_sq, 0.0).sum(axis=2) - (tot * mean).sum(axis=2)
        dof = ns - compared
        variance = within / np.maximum(dof, 1)
        counted &= (dof > 0) & (variance > 0)
        variance = np.where(counted, variance, 1.0)
    between = (n * (mean - mean0[:, :, None]) ** 2).sum(axis=2)
    terms = np.where(counted, between / variance, 0.0)
    chi2 = np.add.accumulate(np.concatenate([np.zeros((1, channels)), terms]), axis=0)[-1]
    df = np.where(counted, compared - 1, 0).sum(axis=0).astype(float)
    return (chi2 - df) / np.sqrt(2 * np.maximum(df, 1))


@settings(derandomize=True, database=None, max_examples=300, deadline=None)
@given(
    st.integers(0, 30),  # cells
    st.integers(1, 5),  # channels
    st.sampled_from([2, 5, 7, 8, 9, 15, 16, 17, 40, 129, 200]),  # command levels: NumPy sums 8 or more pairwise
    st.integers(1, 4),  # min_evidence
    st.integers(0, 2**32 - 1),
    st.booleans(),
)
def test_the_compiled_relevance_is_its_formula_to_the_last_bit(cells, channels, levels, min_evidence, seed, measured):
    rng = np.random.default_rng(seed)
    n = rng.integers(0, 12, size=(cells, channels, levels)).astype(float)
    total = rng.normal(size=n.shape) * n * 10.0 ** rng.integers(-4, 4)
    sq = total**2 / np.maximum(n, 1) + rng.random(n.shape) * n if measured else None
    ta = TypicalActions(channels, levels, scales=2, min_depth=0, min_evidence=1)
    z = ta._z(n, total, sq, min_evidence)
    assert z.tobytes() == relevance_formula(n, total, sq, min_evidence).tobytes()


def experiences(rng, steps):
    """``(key, levels, dg, random)`` of 3 channels in 2-D cells, the second channel's command moving Δgoodness."""
    for _ in range(steps):
        key = tuple(rng.integers(-6, 6, size=2).tolist())
        levels = rng.integers(0, 5, size=3)
        dg = float(levels[1] - 2) * 0.5 + rng.normal()
        yield key, levels, dg, rng.random(3) < 0.5


def explored_arrays(ta):
    """The explored cells' n, total and sq, in the order met (as the relevance reads them)."""
    rows = ta.explored_rows(everything=True)
    return (np.array([r[i] for r in rows]) for i in (2, 3, 4))


def test_the_relevance_of_a_learners_statistics_is_its_formula():
    """Through the public method, over statistics grown by experiences (the arrays as the learner keeps
    them, rows of cells met in order)."""
    rng = np.random.default_rng(5)
    ta = TypicalActions(channels=3, levels=5, scales=3, min_depth=1, min_evidence=2)
    for key, levels, dg, random in experiences(rng, 4000):
        ta.add(key, levels, dg)
        ta.explore(key, levels, dg, random)
    n, total, sq = explored_arrays(ta)
    z = ta.relevance(explored=True, min_evidence=3)
    assert z.tobytes() == relevance_formula(n, total, sq, 3).tobytes()
    assert z[1] > 5 and z[1] == z.max()  # the channel that matters stands out


def test_statistics_keep_at_least_one_scale():
    """The compiled loops index a cell's finest scale: statistics with no scale kept are refused, not
    walked out of their arrays."""
    with pytest.raises(ValueError, match="first_scale 2 must be < scales"):
        TypicalActions(channels=2, levels=5, scales=2, min_depth=2, min_evidence=1, first_scale=2)


def test_a_command_level_off_the_grid_is_refused_and_adds_nothing():
    """Compiled code checks no bounds: a level index off the grid is refused before anything is added."""
    ta = TypicalActions(channels=2, levels=5, scales=2, min_depth=0, min_evidence=1)
    ta.add((0, 0), [1, 2], 1.0)
    ta.explore((0, 0), [1, 2], 1.0, [True, True])
    before = (ta.statistics(), ta.quiet_squares(), [r[2:] for r in ta.explored_rows(everything=True)], ta.cells)
    for bad in ([1, 5], [-1, 0], [1]):
        for key in ((0, 0), (0, 1)):  # a cell met before, and a new one
            with pytest.raises(IndexError, match="one per channel \\(2\\), each in 0..4"):
                ta.add(key, bad, 1.0)
            with pytest.raises(IndexError, match="one per channel \\(2\\), each in 0..4"):
                ta.explore(key, bad, 1.0, [True, True])
    with pytest.raises(IndexError, match="one per channel"):
        ta.bar((0, 0), [0, 7])
    assert ta.barred == {}  # nothing barred by the refused kill
    with pytest.raises(IndexError, match="random-signal mask of 1 channels, not 2"):
        ta.explore((0, 0), [1, 2], 1.0, [True])
    after = (ta.statistics(), ta.quiet_squares(), [r[2:] for r in ta.explored_rows(everything=True)], ta.cells)
    assert repr(after) == repr(before)


def test_the_relevance_asked_between_experiences_is_that_of_all_the_cells_anew():
    """The relevance keeps each explored cell's terms from one call to the next and recomputes only the
    cells changed since: asked again and again between experiences (and with another ``min_evidence``),
    it gives, to the bit, the relevance of a copy of the statistics asked only once."""
    rng = np.random.default_rng(11)
    ta = TypicalActions(channels=3, levels=5, scales=3, min_depth=1, min_evidence=2)
    for step, (key, levels, dg, random) in enumerate(experiences(rng, 3000)):
        ta.learn(key, levels, dg, random)
        if step % 97 == 0:
            evidence = 2 if step % 3 else 3
            n, total, sq = explored_arrays(ta)
            fresh = TypicalActions(channels=3, levels=5, scales=3, min_depth=1, min_evidence=2)
            z = ta.relevance(explored=True, min_evidence=evidence)
            assert z.tobytes() == fresh._z(n, total, sq, evidence).tobytes()


def test_a_learning_step_is_its_add_and_its_explore():
    """``learn`` (one compiled call for a level's two updates) leaves the statistics exactly as ``add``
    then ``explore`` do, and refuses what they refuse, adding nothing."""
    rng = np.random.default_rng(3)
    one = TypicalActions(channels=2, levels=5, scales=3, min_depth=1, min_evidence=1)
    two = TypicalActions(channels=2, levels=5, scales=3, min_depth=1, min_evidence=1)
    for _ in range(500):
        key = tuple(rng.integers(-3, 3, size=3).tolist())
        levels, dg, random = rng.integers(0, 5, size=2), float(rng.normal()), rng.random(2) < 0.5
        one.learn(key, levels, dg, random)
        two.add(key, levels, dg)
        two.explore(key, levels, dg, random)
    state = lambda ta: repr((ta.statistics(), ta.quiet_squares(), ta.explored_rows(everything=True), ta.cells))  # noqa: E731
    assert state(one) == state(two)
    key = next(iter(one.dirty))  # a cell met: the compiled path
    before = state(one)
    for levels, random in (([1, 5], [True, True]), ([-1, 0], [True, True]), ([1, 2], [True])):
        with pytest.raises(IndexError):
            one.learn(key, np.array(levels, dtype=np.int64), 1.0, np.array(random))
    assert state(one) == before
