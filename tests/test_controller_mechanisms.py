"""The learner's mechanisms, each on its own: perception, situation search, the
correlation engine, Bayes pruning, goals and plans."""

import re
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from astrobaby.controller.decision import RandomSignal
from astrobaby.controller.generalization import Feature, correlate, features, peak
from astrobaby.controller.levels import Goal, Plan
from astrobaby.controller.perception import Perception
from astrobaby.controller.pruning import BayesPruning, success_estimate
from astrobaby.controller.schema import Schema
from astrobaby.controller.situations import FlatIndex, NestedIndex
from astrobaby.controller.typical import TypicalActions


def test_quanta_are_calibrated_from_the_channels_own_spread_then_frozen():
    rng = np.random.default_rng(0)
    per = Perception(2, bins=2.0, lag=1, calibration_steps=500)
    for _ in range(500):
        per.observe(rng.normal([0.0, 5.0], [1.0, 100.0]))
    assert per.calibrated
    np.testing.assert_allclose(per.quanta, [0.5, 50.0], rtol=0.1)
    frozen = per.quanta.copy()
    per.observe(np.array([1e6, 1e6]))
    np.testing.assert_array_equal(per.quanta, frozen)


def test_a_jump_in_the_calibration_does_not_coarsen_a_channel_s_quantum():
    """A channel that wraps round once in the calibration (a jump of 2π among changes of a few
    hundredths) keeps the quantum of its ordinary changes: the spread is robust, not the standard
    deviation, which that one jump makes ten times larger."""
    rng = np.random.default_rng(3)
    per = Perception(2, bins=1.0, lag=1, calibration_steps=100, change=True)
    x = np.array([3.0, 3.0])
    for step in range(100):
        x = x + rng.normal(0, 0.05, 2)
        if step == 50:
            x[0] -= 2 * np.pi  # channel 0 wraps round; channel 1 does not
        per.observe(x.copy())
    assert per.calibrated
    np.testing.assert_allclose(per.change_quanta, [0.05, 0.05], rtol=0.25)
    assert per.change_quanta[0] < 1.5 * per.change_quanta[1]


def test_context_is_the_percept_lag_steps_ago_and_an_episode_forgets_it():
    per = Perception(1, bins=1.0, lag=2, calibration_steps=1)
    for v in (1.0, 2.0, 3.0):
        per.observe(np.array([v]))
    assert per.context[0] == 1.0 and per.percept[0] == 3.0
    per.restart()
    per.observe(np.array([9.0]))
    assert per.context is None


@pytest.mark.parametrize("change", [False, True])
def test_a_situations_cells_are_the_same_asked_with_perceptions_own_arrays_or_with_copies(change):
    """Perception knows this step's and the last step's percepts by identity (their cells computed once);
    the cells asked with copies, with other arrays, or for another level's channels are the same numbers."""
    rng = np.random.default_rng(2)
    per = Perception(3, bins=2.0, lag=1, calibration_steps=20, change=change)
    last = None
    for _ in range(60):
        per.observe(rng.normal(size=3))
        if per.context is None or not per.calibrated:
            continue
        now = (per.percept, per.context)
        for channels, fine in ((None, 1.0), ((0, 2), 1.0), ((1,), 2.0)):
            for x, k in (now, last) if last is not None else (now,):
                key = per.key(x, k, channels, fine)
                assert key == per.key(x.copy(), k.copy(), channels, fine)
                fresh = Perception(3, bins=2.0, lag=1, calibration_steps=1, change=change)
                fresh.load(per.quanta, per.change_quanta)
                assert key == fresh.key(x.copy(), k.copy(), channels, fine)
        last = now


def test_nested_cells_are_unions_of_finer_cells():
    idx = NestedIndex(scales=4, min_depth=0)
    for key in [(5, -3), (-8, 7)]:
        path = idx._path(key)
        for coarse, fine in zip(path, path[1:]):
            assert coarse == tuple(k >> 1 for k in fine)  # floor division by 2: nested


class S:
    def __init__(self, key, score, usable=True):
        self.key, self.score, self.usable, self.killed = key, score, usable, False


def test_coarse_to_fine_search_finds_the_exact_situation_first_then_the_nearest_class():
    idx = NestedIndex(scales=3, min_depth=0)
    a, b, c = S((0, 0), 1.0), S((1, 1), 5.0), S((7, 7), 9.0)
    for s in (a, b, c):
        idx.add(s)
    assert idx.search((0, 0)) is a  # the exact situation answers first
    assert idx.search((1, 0)) is b  # unknown: its 2x2 class holds a and b; b is better
    assert idx.search((6, 6)) is c
    b.usable = False
    idx.touch(b)
    assert idx.search((1, 0)) is a  # the cached best was invalidated
    assert idx.search((100, 100)) is None


def test_nested_and_flat_search_agree_on_known_situations():
    rng = np.random.default_rng(1)
    nested, flat = NestedIndex(scales=4, min_depth=3), FlatIndex()
    schemata = [S(tuple(rng.integers(-50, 50, size=3).tolist()), float(rng.normal())) for _ in range(400)]
    for s in schemata:
        nested.add(s)
        flat.add(s)
    for s in schemata[:50]:
        exact = max((t for t in schemata if t.key == s.key), key=lambda t: t.score)
        assert nested.search(s.key) is exact and flat.search(s.key) is exact


def test_typical_actions_average_experiences_per_channel_and_level():
    ta = TypicalActions(channels=2, levels=3, scales=2, min_depth=0, min_evidence=2)
    rng = np.random.default_rng(2)
    for _ in range(400):  # channel 0 matters (level 2 best), channel 1 is noise
        levels = rng.integers(0, 3, size=2)
        ta.add((0, 0), levels, float(levels[0] == 2) * 2.0 + rng.normal(0, 0.1))
    best, value = ta.search((0, 0), desired=1.0)
    assert best[0] == 2 and value[0] > 1.5
    assert best[1] == -1  # every level of the noise channel averages ~2/3 < 1
    assert ta.search((9, 9), desired=1.0)[0] == [-1, -1]


def test_a_search_for_some_channels_answers_them_as_the_search_for_all():
    """The decision asks only for the channels it still needs: each channel's answer is its own."""
    ta = TypicalActions(channels=3, levels=5, scales=3, min_depth=1, min_evidence=2, significance=1.0, bar_scale=1)
    rng = np.random.default_rng(7)
    for _ in range(3000):
        key = tuple(int(k) for k in rng.integers(-4, 4, size=2))
        levels = rng.integers(0, 5, size=3)
        ta.add(key, levels, float(levels[0] - 2) * key[0] + float(levels[2] == 4) + rng.normal(0, 1.0))
    ta.bar((1, 1), [4, 0, 4])
    answered = 0
    for key in [(a, b) for a in range(-5, 5) for b in range(-5, 5)]:
        best, value = ta.search(key, 0.0)
        answered += sum(b >= 0 for b in best)
        for chosen in ([0], [2], [1, 2], [0, 1, 2], []):
            some, some_value = ta.search(key, 0.0, chosen)
            assert [some[ch] for ch in chosen] == [best[ch] for ch in chosen]
            assert [some_value[ch] for ch in chosen] == [value[ch] for ch in chosen]
            assert all(some[ch] == -1 for ch in range(3) if ch not in chosen)
    assert answered > 50  # the statistics name typical commands, on more than one channel


@settings(derandomize=True, database=None, max_examples=40, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.tuples(st.integers(-3, 3), st.integers(-3, 3), st.integers(-3, 3)),
            st.lists(st.integers(0, 4), min_size=3, max_size=3),
            st.floats(-3, 3),
        ),
        min_size=20,
        max_size=300,
    ),
    st.integers(1, 3),
)
def test_statistics_kept_only_from_the_first_scale_read_answer_as_those_of_every_scale(steps, min_depth):
    """The learner keeps no statistics at the scales coarser than ``min_depth`` when its relevance reads
    the random signal's (``first_scale``): every search, quiet command, saved row and the relevance
    from the first scale kept on are those of the statistics of every scale."""
    same_answers_from_the_first_scale(steps, min_depth)


@pytest.mark.parametrize("min_depth", [1, 2, 3])
def test_statistics_from_the_first_scale_answer_many_searches_as_those_of_every_scale(min_depth):
    rng = np.random.default_rng(min_depth)
    steps = [
        (tuple(rng.integers(-6, 6, size=3).tolist()), rng.integers(0, 5, size=3).tolist(), float(rng.normal()))
        for _ in range(3000)
    ]
    assert same_answers_from_the_first_scale(steps, min_depth) > 30  # the searches name typical commands


def same_answers_from_the_first_scale(steps, min_depth: int) -> int:
    """Asserts the same answers of statistics kept from ``min_depth`` as of every scale; returns how many
    channels the searches answered."""
    every, kept = (
        TypicalActions(3, 5, 4, min_depth, min_evidence=2, significance=0.5, bar_scale=1, first_scale=first)
        for first in (0, min_depth)
    )
    for key, levels, dg in steps:
        for ta in (every, kept):
            ta.add(key, levels, dg)
            ta.explore(key, levels, dg, [True, False, True])
    keys = sorted({key for key, _, _ in steps} | {(0, 0, 0), (9, -9, 4)})
    for key in keys:
        for desired in (-1.0, 0.0, 0.5):
            assert kept.search(key, desired) == every.search(key, desired)
            assert kept.search(key, desired, [1]) == every.search(key, desired, [1])
    np.testing.assert_array_equal(kept.quiet(), every.quiet())
    rows = {
        name: [(k, n.tolist(), t.tolist()) for k, n, t in zip(*ta.rows(everything=True))]
        for name, ta in (("every", every), ("kept", kept))
    }
    assert sorted(rows["kept"]) == sorted(rows["every"])  # in another order: each tree's own walk
    restored = {}
    for name, first in (("every", 0), ("kept", min_depth)):  # a knowledge base's rows, in its order
        restored[name] = TypicalActions(3, 5, 4, min_depth, min_evidence=2, significance=0.5, first_scale=first)
        for key, n, total in rows[name]:
            restored[name].load(key, n, total)
    for key in keys:
        assert restored["kept"].search(key, 0.0) == restored["every"].search(key, 0.0)
    np.testing.assert_array_equal(kept.relevance(explored=True), every.relevance(explored=True))
    # over the cells of a scale kept, met in another order (each tree's walk): the same sum, rounded apart
    np.testing.assert_allclose(kept.relevance(depth=min_depth), every.relevance(depth=min_depth), rtol=1e-12)
    with pytest.raises(ValueError, match="no statistics kept at depth 0"):
        kept.relevance(depth=0)
    assert kept.cells == every.cells == len({key for key, _, _ in steps})
    return sum(b >= 0 for key in keys for b in every.search(key, -1.0)[0])


def test_a_killed_schemas_commands_are_typical_no_more_in_its_situation_at_any_scale():
    def stats(bar_scale=0):
        ta = TypicalActions(channels=2, levels=3, scales=2, min_depth=0, min_evidence=2, bar_scale=bar_scale)
        for lv, dg in [(2, 2.0), (1, 1.0), (0, -1.0)] * 5:  # on both channels level 2 is best, then 1
            ta.add((4, 4), [lv, lv], dg)
            ta.add((5, 4), [lv, lv], dg)  # a neighbour in the same coarse cell
        return ta

    ta = stats()
    assert ta.search((4, 4), desired=0.0)[0] == [2, 2]
    ta.bar((4, 4), [2, 0])  # a schema "IF (4, 4) THEN (level 2, level 0)" killed
    best, value = ta.search((4, 4), desired=0.0)
    assert best == [1, 2] and value[0] == pytest.approx(1.0)  # not from the coarse cell, which has level 2 too
    assert ta.search((5, 4), desired=0.0)[0] == [2, 2]  # the neighbour's own rule stands
    assert ta.search((4, 4), desired=1.0)[0] == [-1, 2]  # level 1 does not beat 1.0: no rule left, at any scale
    ta = stats(bar_scale=1)
    ta.bar((2, 2), [2, 2])  # a schema of the coarse cell (abduction.schema_scale 1) killed
    assert ta.search((4, 4), desired=0.0)[0] == ta.search((5, 4), desired=0.0)[0] == [1, 1]


def test_features_cover_channels_deltas_and_pairs():
    names = {f.name for f in features(3)}
    assert {"x0", "x2", "dx1", "x0+x1", "x0-x2", "x1*x2", "x0/x2", "x2/x0"} <= names
    f = Feature("ratio", (0, 1))
    assert f.value(np.array([6.0, 3.0]), np.zeros(2)) == 2.0


def planted(n=600, seed=3, channel=2, permute=None):
    """Schemata whose goodness is high exactly when one channel is near 0.3."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(-3, 3, size=(n, 4))
    k = x + rng.normal(0, 0.1, size=x.shape)
    g = np.exp(-(((x[:, channel] - 0.3) / 0.4) ** 2)) * 3 + rng.normal(0, 0.2, n)
    if permute is not None:
        x, k = x[:, permute], k[:, permute]
    return x, k, g


KW = dict(fuzzy=0.6, share=0.1, cover=0.8, max_bad_inside=0.3, simplicity=0.15)


def test_the_correlation_engine_finds_a_planted_feature_and_its_constant():
    x, k, g = planted()
    found = correlate(x, k, g, **KW)
    assert found is not None and [f.name for f in found.features] == ["x2"]
    assert found.c[0] == pytest.approx(0.3, abs=0.15)
    assert found.bad_inside[0] < 0.1 <= 0.8 <= found.good_inside[0]


def test_the_correlation_engine_follows_a_permuted_channel():
    x, k, g = planted(permute=[3, 1, 0, 2])  # new column j = old column permute[j]: 2 -> 3
    found = correlate(x, k, g, **KW)
    assert [f.name for f in found.features] == ["x3"]


def test_no_feature_in_noise():
    rng = np.random.default_rng(4)
    x = rng.uniform(-3, 3, size=(600, 4))
    assert correlate(x, x.copy(), rng.normal(size=600), **KW) is None


def lucky_episode(seed=0, n=3000):
    """Schemata whose mean Δgoodness peaks at 0 along channel 1 (2 cos x1, noise 0.5), and 60 more from one
    lucky stretch, all good, at x1 near 0.4: the top 5 % by goodness are pulled off the peak."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(-np.pi, np.pi, size=(n + 60, 3))
    x[n:, 1] = rng.normal(0.4, 0.05, 60)
    g = np.concatenate([2 * np.cos(x[:n, 1]) + rng.normal(0, 0.5, n), 2.5 + rng.normal(0, 0.1, 60)])
    return x, x + rng.normal(0, 0.05, x.shape), g


def test_the_peak_of_the_goodness_curve_places_c_where_the_good_schemata_mean_is_pulled_off():
    x, k, g = lucky_episode()
    kw = dict(KW, share=0.05)
    mean, peaked = correlate(x, k, g, **kw), correlate(x, k, g, **kw, peak_window=1.5)
    assert [f.name for f in mean.features] == [f.name for f in peaked.features] == ["x1"]
    assert mean.c[0] > 0.1  # the lucky stretch's pull on the good schemata's mean
    assert abs(peaked.c[0]) < 0.06 and type(peaked.c[0]) is float
    assert peaked.band == mean.band and peaked.good_inside == mean.good_inside
    assert peaked.mean == mean.mean == mean.c  # the good schemata's mean, kept beside the peak


def test_without_a_peak_c_stays_the_good_schemata_mean():
    x, k, _ = lucky_episode()
    g = x[:, 1] + np.random.default_rng(1).normal(0, 0.3, len(x))  # better the larger x1: no top inside
    kw = dict(KW, share=0.05)
    assert correlate(x, k, g, **kw, peak_window=1.5).c == correlate(x, k, g, **kw).c


def test_no_peak_along_a_channel_of_two_values_and_no_warning():
    v = np.repeat([0.0, 1.0], 50)
    g = np.random.default_rng(2).normal(size=100)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert peak(v, g, 0.5, 1.5) is None
        assert peak(np.repeat([0.0, 1.0, 2.0], 50), -((np.repeat([0.0, 1.0, 2.0], 50) - 1) ** 2), 1.2, 1.5) == (
            pytest.approx(1.0)
        )


def test_bayes_estimate_kills_and_promotes():
    assert success_estimate(0, 0) == 0.5 and success_estimate(9, 10) == pytest.approx(10 / 12)
    judge = BayesPruning(enabled=True, threshold=0.35, promote=0.7, min_trials=5)
    s = Schema(1, 0, (0,), np.zeros(1), np.zeros(1), np.zeros(1), 0, desired=0.5)
    for _ in range(4):
        s.stats.add(-1.0, 0.5)
    assert judge.judge(s) is None  # not enough trials yet
    s.stats.add(-1.0, 0.5)
    assert judge.judge(s) == "killed"
    t = Schema(2, 0, (0,), np.zeros(1), np.zeros(1), np.zeros(1), 0, desired=0.5)
    for _ in range(6):
        t.stats.add(2.0, 0.5)
    assert judge.judge(t) == "promoted"
    assert BayesPruning(False, 0.35, 0.7, 5).judge(s) is None  # pruning off: nobody is killed


def test_refinement_averages_the_numbers_of_a_re_encountered_schema():
    s = Schema(1, 0, (0,), np.zeros(1), np.array([1.0]), np.array([1.0]), 0, desired=0.0)
    s.stats.add(1.0, 0.0)
    s.refine(np.array([3.0]), np.array([5.0]), 3.0)
    assert s.stats.mean == 2.0 and s.percept[0] == 2.0 and s.context[0] == 3.0


def test_goals_and_plans():
    f = Feature("channel", (1,))
    plan = Plan((f,), np.array([0.5]), np.array([0.2]), np.array([1.0, 0.0]), n=1)
    x = np.array([9.0, 0.6])
    assert plan.met(x, x) and not plan.met(np.array([9.0, 1.0]), x)
    plan.refine(np.array([0.3]), np.array([0.0, 0.0]))
    assert plan.c[0] == pytest.approx(0.4) and plan.action[0] == pytest.approx(0.5)
    sub = plan.subgoal()
    assert sub.cost(np.array([0.0, 0.8]), x, goal=123.0) == pytest.approx(abs(0.8 - 0.4) / 0.2)
    assert Goal((), 2.0).cost(x, x, goal=5.0) == 3.0


def test_a_plan_is_a_string_of_sub_goals_each_met_within_a_fraction_of_its_band():
    f, g = Feature("channel", (1,)), Feature("channel", (2,))
    plan = Plan((f, g), np.array([0.0, 1.0]), np.array([0.5, 0.5]), np.zeros(2), n=1)
    first, second = plan.subgoals()
    assert first.features == (f,) and second.features == (g,) and second.target == (1.0,)
    x = np.array([9.0, 0.2, 1.0])
    assert first.met(x, x) and not first.met(x, x, fraction=0.2)  # |0.2| <= 0.5 but > 0.1
    assert plan.subgoals(start=1)[0].features == (g,)
    assert not Goal((), 0.0).met(x, x)  # the creator's goal is never "met"


def test_relevance_tells_the_channel_that_moves_the_goal_from_the_ones_that_do_not():
    ta = TypicalActions(channels=3, levels=5, scales=2, min_depth=0, min_evidence=2)
    rng = np.random.default_rng(5)
    for _ in range(3000):
        key = (int(rng.integers(-4, 4)), 0)
        levels = rng.integers(0, 5, size=3)
        sign = 1.0 if key[0] >= 0 else -1.0  # its effect changes sign with the situation
        ta.add(key, levels, sign * (levels[1] - 2) * 0.5 + rng.normal(0, 1.2))
    z = ta.relevance()
    assert z[1] > 10 and abs(z[0]) < 3 and abs(z[2]) < 3


def test_explored_relevance_reads_the_random_signal_only():
    """A policy that commands channel 0 by the situation makes channel 0 look relevant in the plain
    statistics; from the random signal's experiences only, the channel that moves the goal stands out."""
    ta = TypicalActions(channels=2, levels=5, scales=2, min_depth=0, min_evidence=2)
    rng = np.random.default_rng(8)
    for k in range(6000):
        key = (int(rng.integers(-4, 4)), 0)
        sign = 1.0 if key[0] >= 0 else -1.0
        levels = rng.integers(0, 5, size=2)
        policy = k % 2 == 0  # half the steps: channel 0 set by the situation
        if policy:
            levels[0] = 4 if key[0] >= 0 else 0
        d = sign * (levels[1] - 2) * 0.5 + (1.5 * sign if policy else 0.0) + rng.normal(0, 1.0)
        ta.add(key, levels, d)
        ta.explore(key, levels, d, np.array([not policy, True]))
    assert ta.relevance()[0] > 10  # confounded by the policy
    z = ta.relevance(explored=True)
    assert z[1] > 10 and abs(z[0]) < 3


def test_explored_relevance_weighs_each_cell_by_its_own_variance():
    """A channel whose command moves Δgoodness a lot, with a sign that changes within the cell (a couple
    that turns one angle into another, by the pose), explains nothing on average; under the assumed
    variance (π/2, the plain statistics' relevance) its big, noisy level means look relevant, under each
    cell's measured variance (the random signal's) they do not, and the channel with a small effect of
    one sign stands out."""
    ta = TypicalActions(channels=3, levels=5, scales=2, min_depth=0, min_evidence=3)
    rng = np.random.default_rng(11)
    for _ in range(8000):
        key = (int(rng.integers(-4, 4)), 0)
        levels = rng.integers(0, 5, size=3)
        pose = rng.choice([-1.0, 1.0])  # not in the key: the cell mixes both
        d = 0.3 * (levels[0] - 2) + 3.0 * pose * (levels[1] - 2) + rng.normal(0, 0.5)
        ta.add(key, levels, d)
        ta.explore(key, levels, d, np.ones(3, dtype=bool))
    assert ta.relevance(depth=1)[1] > 10  # the same experiences, the variance assumed
    z = ta.relevance(explored=True)
    assert z[0] > 10 and abs(z[1]) < 3 and abs(z[2]) < 3


def test_explored_relevance_is_kept_exactly_through_its_saved_rows():
    """The random signal's statistics, squares included, saved and loaded back give the same relevance."""
    ta = TypicalActions(channels=2, levels=5, scales=2, min_depth=0, min_evidence=3)
    rng = np.random.default_rng(3)
    for _ in range(2000):
        key = (int(rng.integers(-4, 4)), int(rng.integers(-2, 2)))
        levels = rng.integers(0, 5, size=2)
        ta.explore(key, levels, 0.4 * (levels[1] - 2) + rng.normal(), rng.random(2) < 0.7)
    again = TypicalActions(channels=2, levels=5, scales=2, min_depth=0, min_evidence=3)
    for row in ta.explored_rows(everything=True):
        again.load_explored(*row)
    np.testing.assert_array_equal(again.relevance(explored=True), ta.relevance(explored=True))


def test_a_new_level_judges_the_remembered_trials_as_the_live_goodness_would():
    """replay: the second difference of the new goal's cost, in the level's running units,
    credited to the step before, and nothing across an episode restart."""
    from astrobaby.controller.experience import Goodness, replay
    from astrobaby.controller.levels import Level

    goal = Goal((Feature("channel", (0,)),), (0.0,), (1.0,))
    xs = [3.0, 2.0, 1.5, 1.4, 2.0, None, 5.0, 4.0, 3.5]
    trials = [
        None if x is None else (np.array([x]), np.array([x]), np.array([k]), np.array([True])) for k, x in enumerate(xs)
    ]
    out = list(replay(Level(9, goal, 0), trials))
    assert [int(t[2][0]) for t in out] == [1, 2, 3, 7]  # the step that acted
    raw = [(2.0 - 1.5) - (3.0 - 2.0), (1.5 - 1.4) - (2.0 - 1.5), (1.4 - 2.0) - (1.5 - 1.4), (4.0 - 3.5) - (5.0 - 4.0)]
    ref = Level(9, goal, 0)
    assert [t[4] for t in out] == pytest.approx([Goodness.judge(ref, d) for d in raw])


@pytest.mark.parametrize(
    "options, words",
    [
        ({"sequence": True}, r"sequence: unknown field: moved to decomposition.mode \(string\)"),
        ({"bins": 2.0}, "bins: unknown field: moved to perception.bins"),
        ({"level_bootstrap": True}, "moved to bootstrap.per_level"),
        ({"extend_plans": True}, "extend_plans: unknown field: moved to nowhere: deleted"),
        ({"perception": {"hold": 1}}, r"perception.hold: unknown field \(it is bootstrap.hold\)"),
        ({"perception": {"bin": 2.0}}, r"perception.bin: unknown field \(did you mean 'bins'\?\)"),
        ({"bootstrap": {"evidence": 2}}, r"bootstrap.evidence: unknown field$"),
        ({"attention": {"focus": None, "explored": True}}, "explored needs focus"),
        ({"decomposition": {"others": "loud"}}, "decomposition.others"),
        ({"perception": {"scales": 2, "min_depth": 2}}, r"min_depth must be < scales \(2\)"),
        ({"preset": "plane-v9"}, "preset: Input should be 'defaults-v1', 'plane-v1' or 'space-v1'"),
    ],
)
def test_learner_v1_names_and_bad_combinations_are_refused_with_where_to_look(options, words):
    from astrobaby.controller.parameters import LearnerParams
    from astrobaby.cosim.params import validate

    with pytest.raises(ValueError) as err:
        validate(LearnerParams, {"percept_size": 2, "action_size": 2, **options})
    assert re.search(words, f"{'.'.join(map(str, err.value.path))}: {err.value.message}"), err.value


def test_a_preset_replaces_the_defaults_and_the_blocks_own_keys_go_on_top():
    from astrobaby.controller.parameters import PRESETS, LearnerParams

    default = LearnerParams(percept_size=2, action_size=2)
    plane = LearnerParams(percept_size=2, action_size=2, preset="plane-v1")
    assert default.decomposition.mode == "parallel" and plane.decomposition.mode == "string"
    assert plane.generalization.min_schemata == PRESETS["plane-v1"]["generalization"]["min_schemata"]
    mine = LearnerParams(
        percept_size=2, action_size=2, preset="plane-v1", generalization={"min_schemata": 100}, decomposition={}
    )
    assert mine.generalization.min_schemata == 100  # the block's key on top
    assert mine.generalization.fuzzy == plane.generalization.fuzzy  # the preset's others kept (merged, not replaced)
    assert mine.decomposition == plane.decomposition
    # focus off: explored, on by default, goes with it
    assert LearnerParams(percept_size=2, action_size=2, attention={"focus": None}).attention.explored is False


def exploring_learner(explore):
    from astrobaby.controller import schema_learner

    learner = schema_learner(
        "l",
        {
            "percept_size": 1,
            "action_size": 3,
            "perception": {"calibration_steps": 10**9},
            "bootstrap": {"hold": 1, "explore": explore},
        },
    )
    learner.setup(0.0)
    out = []
    for k in range(400):
        learner.set({"percept": np.array([float(k)]), "goal": 1.0})
        learner.step(k * 0.1, 0.1)
        out.append(learner.get(["action"])[0])
    learner.terminate()
    return np.array(out)


def test_doublet_exploration_sends_one_channel_a_command_then_its_mirror():
    a = exploring_learner("doublet")
    assert np.all((a != 0).sum(axis=1) <= 1)  # one channel at a time
    np.testing.assert_array_equal(a[1::2], -a[0::2])  # then its mirror about mid-range
    assert np.abs(a.sum(axis=0)).max() == 0 and (a != 0).any(axis=0).all()
    one = exploring_learner("one")
    assert np.all((one != 0).sum(axis=1) <= 1) and np.abs(one.sum(axis=0)).max() > 0


def test_the_context_as_a_change_gets_quanta_of_its_own():
    per = Perception(1, bins=1.0, lag=1, calibration_steps=400, change=True)
    rng = np.random.default_rng(6)
    x = 0.0
    for _ in range(400):  # a slow walk: wide spread, small changes
        x += rng.normal(0, 0.01)
        per.observe(np.array([x]))
    assert per.change_quanta[0] < per.quanta[0] / 5
    key = per.key(np.array([1.0]), np.array([0.9]))
    assert key == (int(np.floor(1.0 / per.quanta[0])), int(np.floor(0.1 / per.change_quanta[0])))


def test_the_knowledge_base_keeps_what_the_learner_acts_on(tmp_path):
    """Snapshot, then restore into a frozen learner: every level's experience statistics (at every
    nested scale), its commanded channels, quiet commands and killed rules come back as they were, so a frozen
    or exported learner decides as the learner did -- not from its baby schemata alone."""
    from astrobaby.controller import schema_learner

    params = {
        "percept_size": 2,
        "action_size": 2,
        "preset": "plane-v1",
        "perception": {"calibration_steps": 50},
        "generalization": {"min_schemata": 60, "every": 50},
        "pruning": {"bayes": True, "min_trials": 2, "kill_threshold": 0.6},  # killed rules stay out
        "run_dir": str(tmp_path),
        "seed": 3,
    }
    live = schema_learner("l", params)
    live.setup(0.0)
    x, v, rng = 3.0, 0.0, np.random.default_rng(1)
    for k in range(3000):  # a double integrator whose goal is its position
        if k % 300 == 0:
            live.set({"episode": 1})
            x, v = rng.uniform(-5, 5), 0.0
        live.set({"percept": np.array([x, rng.normal()]), "goal": x})
        live.step(k * 0.2, 0.2)
        v += 0.2 * 0.5 * live.get(["action"])[0][0]
        x += 0.2 * v
    assert len(live.chain.levels) >= 2 and any(lv.commands is not None for lv in live.chain.levels)
    before = [(lv.id, lv.typical.statistics(), lv.typical.quiet_squares(), lv.commands) for lv in live.chain.levels]
    quiet = [lv.typical.quiet().tolist() for lv in live.chain.levels]
    barred = [lv.typical.barred for lv in live.chain.levels]
    assert any(barred), "no schema was killed"
    live.terminate()
    frozen = schema_learner("f", dict(params, frozen=True))
    frozen.setup(0.0)
    after = [(lv.id, lv.typical.statistics(), lv.typical.quiet_squares(), lv.commands) for lv in frozen.chain.levels]
    assert [a[0] for a in after] == [b[0] for b in before]
    for (_, s0, sq0, c0), (_, s1, sq1, c1) in zip(before, after):
        assert s1.keys() == s0.keys()
        for path in s0:
            assert s1[path][0] == s0[path][0]
            np.testing.assert_allclose(s1[path][1], s0[path][1], rtol=0, atol=0)
            np.testing.assert_allclose(s1[path][2], s0[path][2], rtol=1e-12, atol=1e-12)
        assert sq1 == sq0
        assert (c0 is None and c1 is None) or np.array_equal(c0, c1)
    assert [lv.typical.quiet().tolist() for lv in frozen.chain.levels] == quiet
    assert [lv.typical.barred for lv in frozen.chain.levels] == barred


def test_every_preset_is_valid_and_differs_from_the_defaults_in_every_value_it_names():
    from astrobaby.controller.parameters import PRESETS, LearnerParams

    default = LearnerParams(percept_size=2, action_size=2)
    for name, groups in PRESETS.items():
        p = LearnerParams(percept_size=2, action_size=2, preset=name)
        for group, fields in groups.items():
            for field, value in fields.items():
                assert getattr(getattr(p, group), field) == value, (name, group, field)
                assert getattr(getattr(default, group), field) != value, f"{name}: {group}.{field} is the default"


@pytest.mark.parametrize("hold", [1, 3])
def test_the_random_signal_drawn_ahead_gives_and_keeps_what_one_draw_at_a_time_would(hold):
    """The bootstrap's signal takes its draws from the generator a block at a time; the commands are
    those of one draw per command, and the state it keeps, at any moment (within a block, at its end),
    is the state of a generator that drew only what was given, so that a resumed signal goes on exactly."""
    grid = np.linspace(-1.0, 1.0, 5)[None, :].repeat(3, axis=0) * np.array([[1.0], [2.0], [3.0]])
    signal = RandomSignal(grid, np.random.default_rng(7), "all", hold)
    plain = np.random.default_rng(7)
    rows = np.arange(3)
    for n in range(2 * RandomSignal.BLOCK + 5):
        if n % hold == 0:
            expected = grid[rows, plain.integers(0, 5, size=3)]
        assert np.array_equal(signal(), expected)
        if n in (0, 10, RandomSignal.BLOCK * hold - 1, RandomSignal.BLOCK * hold):
            assert signal.state == plain.bit_generator.state
            resumed = RandomSignal(grid, np.random.default_rng(0), "all", hold)
            resumed.state = signal.state
            twin = np.random.default_rng(0)
            twin.bit_generator.state = plain.bit_generator.state
            assert np.array_equal(resumed(), grid[rows, twin.integers(0, 5, size=3)])


def _fed(goals, new_episode_at=(), run_dir=None, **more):
    """A fresh learner fed the creator's goal values ``goals`` (target 2), an episode starting at
    each step of ``new_episode_at``; its percept is noise."""
    from astrobaby.controller import schema_learner

    params = {"percept_size": 1, "action_size": 1, "target": 2.0, "seed": 4, "run_dir": run_dir, **more}
    learner = schema_learner("l", params)
    learner.setup(0.0)
    rng = np.random.default_rng(2)
    for k, g in enumerate(goals):
        if k in new_episode_at:
            learner.set({"episode": 1})
        learner.set({"percept": np.array([rng.normal()]), "goal": float(g)})
        learner.step(k * 0.2, 0.2)
    return learner


def _ahead(learner) -> list[int]:
    return [e["step"] for e in learner.events.items if e["kind"] == "goal judged ahead"]


def test_the_creators_goal_is_judged_ahead_once_it_passes_its_target_within_an_episode(tmp_path):
    """With ``decomposition.goal_anticipation`` null the learner chooses from its own data: a goal
    on one side of its target (a distance brought to 0) is judged as it is; from the first step at
    which it is seen on the other side of its target than earlier in the episode, it is judged
    ``decomposition.anticipation`` lags ahead, and level 1 -- no goal passed yet -- starts over,
    its schemata (judged with the other cost) uncounted.  The choice is kept by the knowledge
    base; a number given for the option fixes it."""
    k = np.arange(600)
    above = 3 + np.sin(k / 5)  # never at or below the target 2
    one_side = _fed(above)
    assert _ahead(one_side) == [] and one_side.chain.levels[0].goal.anticipation == 0
    assert len(one_side.chain.levels[0].schemata) > 0
    flipped = np.where(k < 300, above, 4 - above)  # below the target from step 300 on
    assert _ahead(_fed(flipped, new_episode_at=(0, 300))) == []  # on the other side in the next episode only
    crossed = _fed(flipped, run_dir=str(tmp_path))
    assert _ahead(crossed) == [301]  # the 301st step saw the first value below the target
    first = crossed.chain.levels[0]
    assert first.goal.anticipation == crossed.p.decomposition.anticipation == 6
    assert first.schemata and min(s.created for s in first.schemata) > 301
    assert crossed.get(["n_schemata"])[0] == len(first.schemata)
    crossed.terminate()
    resumed = _fed(flipped[:50], run_dir=str(tmp_path), resume=str(tmp_path))
    assert resumed.chain.goal_ahead and resumed.chain.levels[0].goal.anticipation == 6 and _ahead(resumed) == []
    fixed = _fed(flipped, decomposition={"goal_anticipation": 0})
    assert _ahead(fixed) == [] and fixed.chain.levels[0].goal.anticipation == 0


def test_a_goal_with_another_target_keeps_every_other_field():
    """``Goal.with_target`` builds the goal directly (for speed): it must equal ``dataclasses.replace``,
    whatever fields the goal has."""
    import dataclasses

    g = Goal((Feature("channel", (1,)), Feature("delta", (1,))), (0.1, 0.0), (0.5, 0.02), 3.0)
    assert g.with_target((0.2, 0.0)) == dataclasses.replace(g, target=(0.2, 0.0))
    assert {f.name for f in dataclasses.fields(Goal)} == {"features", "target", "band", "anticipation"}
