"""plant.world and its effect on the robot: beacon motion, currents, obstacles."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from astrobaby.plant.robot import exudyn_robot
from astrobaby.plant.world import Beacon, Currents, Obstacles

DT = 0.01


def make(**parameters):
    r = exudyn_robot("robot", parameters)
    r.setup(0.0)
    return r


def test_beacon_path_interpolates_and_holds():
    b = Beacon([9, 9, 9], path=[[1, 0, 0, 0], [3, 2, 4, 0]])
    assert_allclose(b.at(0.0), [0, 0, 0])
    assert_allclose(b.at(2.0), [1, 2, 0])
    assert_allclose(b.at(10.0), [2, 4, 0])
    v = Beacon([1, 2, 3], velocity=[1, 0, -1])
    v.t0 = 2.0
    assert_allclose(v.at(4.0), [3, 2, 1])
    assert not Beacon([1, 2, 3]).moving


def test_moving_beacon_followed_by_outputs():
    path = [[0, 5, 0, 0], [1, 5, 5, 0], [2, 0, 5, 5]]
    r = make(beacon={"path": path})
    ref = Beacon([0, 0, 0], path=path)
    for k in range(200):
        r.step(k * DT, DT)
        b, dist = r.get(["beacon", "distance"])
        assert_allclose(b, ref.at((k + 1) * DT), atol=1e-12)
        assert dist == pytest.approx(np.linalg.norm(b - r.get(["position"])[0]), rel=1e-12)
    r.terminate()
    r = make(beacon={"position": [1, 0, 0], "velocity": [0, 1, 0]})
    for k in range(100):
        r.step(k * DT, DT)
    assert_allclose(r.get(["beacon"])[0], [1, 1, 0], atol=1e-12)
    r.terminate()


def test_currents_field():
    c = Currents([1, 0, 0], [0, 2, 0], 4.0, [0.5, 0, 0])
    assert_allclose(c.at(np.array([math.pi, 0, 0]), 1.0), [1, 2 * math.sin(math.pi / 2 + math.pi / 2), 0], atol=1e-12)
    assert not Currents([0] * 3, [0] * 3, 1.0, [0] * 3).active


def test_constant_current_pushes_the_robot():
    r = make(currents={"force": [0.0, 2.0, 0.0]})
    for k in range(100):
        r.step(k * DT, DT)
    assert_allclose(r.get(["position"])[0], [0, 0.5 * 2.0 / 10.0, 0], rtol=1e-9, atol=1e-15)
    r.terminate()


def test_oscillating_current_is_held_per_step():
    """A(sin) current with period 2 s: velocity follows the integral of the held force."""
    r = make(currents={"amplitude": [1.0, 0.0, 0.0], "period": 2.0})
    v = 0.0
    for k in range(150):
        v += math.sin(math.pi * k * DT) / 10.0 * DT
        r.step(k * DT, DT)
    assert r.get(["velocity"])[0][0] == pytest.approx(v, rel=1e-9)
    r.terminate()


def test_obstacle_segment_entries():
    obs = Obstacles([[5, 0, 0]], [0.5], robot_radius=0.1)
    inside = obs.inside(np.zeros(3))
    n, inside = obs.entries(np.zeros(3), np.array([10.0, 0, 0]), inside)  # jumps right through
    assert n == 1 and not inside[0]
    n, inside = obs.entries(np.array([4.5, 0, 0]), np.array([4.7, 0, 0]), inside)
    assert n == 1 and inside[0]
    n, inside = obs.entries(np.array([4.7, 0, 0]), np.array([4.8, 0, 0]), inside)
    assert n == 0, "staying inside is not a new entry"
    surface, k = obs.nearest(np.array([5.0, 2.0, 0]))
    assert (surface, k) == (pytest.approx(1.4), 0)


def test_collisions_counted_when_flying_through_obstacles():
    obstacles = [
        {"center": [2.0, 0.0, 0.0], "radius": 0.3},
        {"center": [4.0, 0.2, 0.0], "radius": 0.3},
        {"center": [3.0, 3.0, 0.0], "radius": 0.3},
    ]
    r = make(
        start_velocity=[2.0, 0.0, 0.0],
        radius=0.2,
        obstacles=obstacles,
        sensors={"obstacle_range": {"enabled": True}, "obstacle_bearing": {"enabled": True}},
    )
    sensors = r.get(["sensors"])[0]
    assert sensors[4] == pytest.approx(2.0 - 0.5) and sensors[5:] == pytest.approx([0.0, 0.0])
    counts = []
    for k in range(300):
        r.step(k * DT, DT)
        counts.append(r.get(["collisions"])[0])
    assert counts[-1] == 2.0 and counts[50] == 0.0 and counts[120] == 1.0
    r.reset(0.0)
    assert r.get(["collisions"]) == [0.0]
    r.terminate()
