"""What stage 3's level changed (analysis/stages.py): the angle error's overshoot per episode, and its
chatter and overshoot over the episodes before an event against as many after, on hand-made traces."""

import numpy as np
import pytest

from astrobaby.analysis.attitude import Axis
from astrobaby.analysis.stages import overshoots, settling
from astrobaby.analysis.traces import Trace

DT = 0.2


def trace(episodes: list[np.ndarray]) -> Trace:
    e = np.concatenate(episodes)
    episode = np.concatenate([np.full(len(x), k) for k, x in enumerate(episodes)])
    n = len(e)
    nan = np.full(n, np.nan)
    axis = Axis("yaw", 0, 2, 0, 1.0, 1.0)
    return Trace(axis, np.arange(n) * DT, np.arange(n), e, nan, nan, nan, episode, DT, True)


def test_an_episode_s_overshoot_is_its_swing_through_the_target_once_it_gets_there():
    crosses_twice = np.array([0.5, 0.3, 0.1, -0.05, -0.2, -0.1, 0.02, 0.3, -0.4])
    never_crosses = np.array([0.4, 0.3, 0.2])
    crosses_once = np.array([0.3, -0.1, -0.25, -0.2])
    wraps = np.array([3.1, -3.1, -3.0])  # a jump through +-pi is not a crossing
    t = trace([crosses_twice, never_crosses, crosses_once, wraps])
    np.testing.assert_allclose(overshoots(t.e, t.episode), [0.2, 0.25])


def swinging(amplitude: float, turns: int = 4) -> np.ndarray:
    """An approach from 1 rad, then a swing of ``amplitude`` through the target."""
    phase = np.linspace(0.0, turns * np.pi, turns * 20 + 1)[1:]
    return np.r_[np.linspace(1.0, 0.02, 10), amplitude * np.sin(phase + 0.01)]


def test_the_chatter_and_overshoot_before_an_event_are_set_against_as_many_episodes_after():
    t = trace([swinging(0.2)] * 3 + [swinging(0.1)] + [swinging(0.05)] * 2)
    event = int(t.step[t.episode == 3][5])
    s = settling(t, event, episodes=20)  # 3 episodes before, 2 after: 2 of each
    assert s.episodes == 2
    assert s.chatter_before == pytest.approx(0.2, rel=0.01) and s.chatter_after == pytest.approx(0.05, rel=0.01)
    assert s.overshoot_before == pytest.approx(0.2, rel=0.01) and s.overshoot_after == pytest.approx(0.05, rel=0.01)
    assert s.chatter_drop == pytest.approx(4.0, rel=0.02) and s.overshoot_drop == pytest.approx(4.0, rel=0.02)
    assert settling(t, int(t.step[t.episode == 0][3])) is None  # nothing before the first episode
    assert settling(t, int(t.step[-1])) is None  # nor after the last


def test_stage_1_is_the_finding_of_the_plan_kept_not_of_one_dropped():
    """Case 1 (generalization.judge_after): the plan found at step 300 is dropped at 4 000 and another
    is found at 4 300; stage 1 on the angle of channel 1 is the second finding."""
    from astrobaby.analysis.stages import detect

    def found(step, c):
        return {"step": step, "kind": "feature found", "feature": "x1", "channels": [1], "c": c}

    events = [found(300, 0.93), {"step": 4000, "kind": "plan dropped", "level": 1}, found(4300, 0.02)]
    stages = detect(events, [], channel=1)
    assert (stages.null_angle, stages.null_angle_feature) == (4300, "x1 = 0.02")
    kept = detect(events[:1], [], channel=1)
    assert (kept.null_angle, kept.null_angle_feature) == (300, "x1 = 0.93")
