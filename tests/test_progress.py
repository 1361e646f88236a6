"""Re-evaluation (controller/progress.py): a sub-goal level that makes no progress on its goal has
the channels re-chosen -- the commanded channel least relevant to its level, beyond each level's
most relevant one, is taken from that level for good; a level that progresses, or levels that each
command one channel only, are left as they are; what it keeps goes into the knowledge base."""

from __future__ import annotations

import csv

import numpy as np

from astrobaby.controller.attention import Attention
from astrobaby.controller.events import Events
from astrobaby.controller.generalization import Feature
from astrobaby.controller.levels import Goal, Level
from astrobaby.controller.progress import Progress


class Relevance:
    """A level's typical actions as far as the attention and the review read them: a fixed z-score
    per channel."""

    def __init__(self, z):
        self.z = np.array(z, dtype=float)

    def relevance(self, depth: int = 0, min_evidence: int = 3, explored: bool = False) -> np.ndarray:
        return self.z.copy()


def level(id_: int, channel: int, z, commands) -> Level:
    """A level pursuing "make x<channel> = 0 (±1)" that commands ``commands``."""
    lv = Level(id_, Goal((Feature("channel", (channel,)),), (0.0,), (1.0,)), 0, typical=Relevance(z))
    lv.commands = np.array(commands, dtype=bool)
    return lv


def chain() -> list[Level]:
    """The creator's level (a plan's, so no sub-goal), a level on channels 1 and 3 (1 the less
    relevant to it) and one on channel 2."""
    top = Level(1, Goal((), 0.0), 0, typical=Relevance([9.0, 0.0, 0.0, 0.0]))
    top.plan, top.commands = object(), np.array([True, False, False, False])
    return [top, level(2, 1, [0.0, 30.0, 5.0, 60.0], [0, 1, 0, 1]), level(3, 2, [0.0, 1.0, 40.0, 1.0], [0, 0, 1, 0])]


def episodes(review: Progress, levels: list[Level], met: dict[int, list[float]], steps: int = 20) -> list:
    """Episodes in which levels 2 and 3 meet their goals in the given shares of the steps; the
    levels a channel was dropped from, per episode."""
    out = []
    for k in range(len(met[2])):
        for i in range(steps):  # level 2's goal is on x1, level 3's on x2
            x = np.array([0.0, 0.0 if i < met[2][k] * steps else 5.0, 0.0 if i < met[3][k] * steps else 5.0])
            review.observe(levels, x, x)
        out.append(review.episode_end(levels))
    return out


def test_a_level_with_no_progress_has_the_least_relevant_channel_of_a_level_with_two_taken():
    levels, events = chain(), Events(lambda: 7)
    review = Progress(window=5, margin=0.05, explored=True, events=events)
    # level 2 progresses (0.3 -> 0.9); level 3 is stuck at a half
    dropped = episodes(review, levels, {2: [0.3] * 5 + [0.9] * 5, 3: [0.5] * 10})
    assert dropped[:9] == [None] * 9 and dropped[9] is levels[1]  # reviewed once two windows are in
    assert levels[1].commands.tolist() == [False, False, False, True]  # channel 1 (z 30 of 60) went
    assert levels[1].excluded.tolist() == [False, True, False, False]
    assert levels[2].commands.tolist() == [False, False, True, False]
    (event,) = events.items
    assert event["kind"] == "channel dropped" and event["level"] == 2 and event["channel"] == 1
    assert event["stuck"] == 3 and event["relevance"] == 0.5 and event["met"] == [0.5, 0.5]
    assert all(not lv.record and lv.shares is None for lv in levels[1:])  # every record starts over


def test_levels_that_progress_keep_their_channels():
    levels = chain()
    review = Progress(window=5, margin=0.05, explored=True, events=Events(lambda: 0))
    rising = [0.1 * k for k in range(10)]
    assert episodes(review, levels, {2: rising, 3: rising}) == [None] * 10
    assert levels[1].commands.tolist() == [False, True, False, True] and levels[1].excluded is None


def test_with_one_channel_per_level_there_is_nothing_to_re_choose():
    levels = chain()
    levels[1].commands = np.array([False, False, False, True])
    events = Events(lambda: 0)
    review = Progress(window=5, margin=0.05, explored=True, events=events)
    assert episodes(review, levels, {2: [0.5] * 12, 3: [0.5] * 12}) == [None] * 12
    assert events.items == [] and all(lv.excluded is None for lv in levels)


def test_the_attention_does_not_give_a_dropped_channel_back():
    levels = chain()
    levels[1].excluded = np.array([False, True, False, False])
    Attention(focus=0.5, explored=True, parallel=True)(levels)
    assert levels[1].commands.tolist() == [False, False, False, True]  # channel 1 (0.5 of the best) not back
    levels[1].excluded = np.array([False, False, False, True])  # its best taken: the next best leads
    Attention(focus=0.5, explored=True, parallel=True)(levels)
    assert levels[1].commands.tolist() == [False, True, False, False]


def test_the_knowledge_base_keeps_the_records_and_the_channels_taken(tmp_path):
    """A run whose review has dropped a channel, cut and restored: the channels taken, the records,
    the relevance sums and the episode's counts come back as they were."""
    from astrobaby.controller import schema_learner
    from astrobaby.controller.knowledge import KnowledgeBase
    from astrobaby.controller.store import restore

    params = {
        "percept_size": 3,
        "action_size": 4,
        "generalization": {"min_schemata": 60, "every": 50},
        "perception": {"calibration_steps": 50},
        "attention": {"progress_window": 5},
        "run_dir": str(tmp_path),
        "seed": 3,
    }
    live = schema_learner("l", params)
    live.setup(0.0)
    live.chain.levels = chain()
    for lv in live.chain.levels:
        made = live.chain.level(lv.id, lv.goal, 0)
        made.typical.relevance = lv.typical.relevance
        lv.typical = made.typical
    live.chain.levels[0].plan = None
    episodes(live.progress, live.chain.levels, {2: [0.2] * 12, 3: [0.4] * 10 + [0.6, 0.6]})
    live.progress.observe(live.chain.levels, np.zeros(3), np.zeros(3))  # an episode under way
    before = [(lv.excluded, list(lv.record), lv.shares, lv.episode_steps, lv.episode_met) for lv in live.chain.levels]
    assert before[1][0].tolist() == [False, True, False, False] and before[2][1] == [0.6, 0.6]
    live.terminate()
    kb = KnowledgeBase(tmp_path / "kb.sqlite", fresh=False, read_only=True)
    try:
        back = restore(kb, live.p, live.grid, live.chain.level)
    finally:
        kb.close()
    after = [(lv.excluded, lv.record, lv.shares, lv.episode_steps, lv.episode_met) for lv in back.levels]
    for (x0, *rest0), (x1, *rest1) in zip(before, after):
        assert (x0 is None and x1 is None) or x0.tolist() == x1.tolist()
        assert rest0 == rest1


def test_a_run_cut_while_its_levels_keep_records_resumes_to_the_same_re_choice(tmp_path):
    """beacon.yaml (the defaults' generalization), seed 4, reviewed every 3 episodes, each level commanding
    every channel of at least a twentieth of its best one's relevance: the goal is passed at step 5 300, the
    attention re-chooses channels at 5 700 and again at 8 900 (level 1 gives channel 1 back).  Cut at 8 510
    (an episode's end, with the levels' records begun and the re-choice still ahead) and resumed, the run
    gives the same rows as one run, the channels re-chosen at the same steps.  (The review's own drop,
    which this test cut before on seed 3, fires on none of seeds 1-13 since the changes' quanta leave out
    their jumps, 2026-12-25: each level commands its best channel; tests above drop by hand.)"""
    from pathlib import Path

    from policies import with_defaults

    from astrobaby.controller.knowledge import KnowledgeBase
    from astrobaby.cosim.cli import main

    text = (Path(__file__).resolve().parent.parent / "scenarios" / "beacon.yaml").read_text()
    text = with_defaults(text, "generalization")  # the first generalization over 3000 schemata, not 6000
    scenario = tmp_path / "beacon.yaml"
    scenario.write_text(
        text.replace("      target: 0.0\n", "      target: 0.0\n      attention: {progress_window: 3, focus: 0.05}\n")
    )
    whole, out = tmp_path / "whole", tmp_path / "cut"

    def run(folder, steps, *more):
        return main(
            ["run", str(scenario), "-o", str(folder), "--seed", "4", "--steps", str(steps), "--no-progress", *more]
        )

    def chosen(folder):
        kb = KnowledgeBase(folder / "kb.sqlite", fresh=False, read_only=True)
        try:
            return kb.event_steps("channels chosen")
        finally:
            kb.close()

    assert run(whole, 9000) == 0
    with open(whole / "episodes.csv", newline="") as f:  # the cut is an episode's end
        assert 8510 in {int(r["start_step"]) for r in csv.DictReader(f)}
    assert 8900 in chosen(whole) and max(chosen(whole)) == 8900
    assert run(out, 8510) == 0
    assert 8900 not in chosen(out)
    assert run(out, 9000 - 8510, "--resume", str(out)) == 0
    for name in ("episodes.csv", "signals.csv"):
        assert (out / name).read_bytes() == (whole / name).read_bytes()
    assert chosen(out) == chosen(whole)


def test_a_plan_s_level_chooses_among_the_channels_its_sub_goal_levels_do_not_want():
    """In ``parallel``, a channel that matters most to the creator's level and to a sub-goal level (a
    couple that turns the thrust toward the goal, and turns the sub-goal's angle) goes to the sub-goal
    level; the creator's level takes what matters most to it among the rest (the main engine), where
    a tie of the two shares (1.0 each) gave it to the creator's level, and the main engine to nobody."""
    top = Level(1, Goal((), 0.0), 0, typical=Relevance([19.9, 1.6, 40.6, 3.6]))
    top.plan = object()
    levels = [top, level(2, 1, [0.7, -0.8, -0.8, 10.6], [0] * 4), level(3, 2, [0.4, -0.1, 9.3, 1.2], [0] * 4)]
    for lv in levels:
        lv.commands = None  # none chosen yet
    events = Events(lambda: 0)
    Attention(0.5, explored=True, parallel=True, events=events)(levels)
    assert [np.flatnonzero(lv.commands).tolist() for lv in levels] == [[0], [3], [2]]
    assert [e["channels"] for e in events.items] == [[0], [3], [2]]


def test_a_sub_goal_level_keeps_only_its_most_relevant_channel_from_the_plan_s_level():
    """A channel a sub-goal level wants beside its best one (with a low ``focus``, a noise-level z) is
    not reserved for it: the creator's level, to which it matters most, takes it."""
    top = Level(1, Goal((), 0.0), 0, typical=Relevance([18.9, 0.7, 1.5, 1.8]))
    top.plan = object()
    levels = [top, level(2, 1, [-0.9, 0.7, 0.2, 13.9], [0] * 4), level(3, 2, [0.66, 0.0, 12.3, -1.2], [0] * 4)]
    for lv in levels:
        lv.commands = None
    Attention(0.05, explored=True, parallel=True, events=Events(lambda: 0))(levels)
    assert [np.flatnonzero(lv.commands).tolist() for lv in levels] == [[0], [1, 3], [2]]


def test_each_change_of_a_level_s_channels_is_an_event_and_a_level_left_with_none_says_so():
    """The attention's choices are events ("channels chosen", with the relevance they were made by); in
    ``parallel``, two levels whose most relevant channel is the same: the first keeps it, and the event
    says that the other commands nothing (excluded channels' relevance is None)."""
    levels, events = chain(), Events(lambda: 11)
    attention = Attention(focus=0.5, explored=True, parallel=True, events=events)
    levels[1].typical.z = np.array([0.0, 20.0, 5.0, 60.0])
    attention(levels)
    assert [(e["level"], e["channels"]) for e in events.items] == [(2, [3])]  # channel 1 (20 / 60 < 0.5) goes
    assert events.items[0]["relevance"] == [0.0, 20.0, 5.0, 60.0] and events.items[0]["step"] == 11
    attention(levels)
    assert len(events.items) == 1  # nothing changed, nothing said
    levels[1].excluded = np.array([False, False, False, True])  # level 2 loses channel 3 for good ...
    levels[1].typical.z = np.array([0.0, 1.0, 45.0, 0.0])  # ... and channel 2, level 3's, becomes its best
    attention(levels)
    assert [(e["level"], e["channels"]) for e in events.items[1:]] == [(2, [2]), (3, [])]
    assert events.items[1]["relevance"] == [0.0, 1.0, 45.0, None]
