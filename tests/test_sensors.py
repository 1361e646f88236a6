"""plant.sensors: geometry against scipy, noise statistics, dropout."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from astrobaby.plant.sensors import SensorGroup, SensorSuite, direction_angles, target_reading, to_body


def reference_reading(rotvec, x, target):
    """Independent: scipy's rotation matrix, numpy linear algebra."""
    R = Rotation.from_rotvec(rotvec).as_matrix()
    w = np.asarray(target, float) - np.asarray(x, float)
    dist = np.linalg.norm(w)
    d = R.T @ (w / dist)
    return dist, np.arctan2(d[1], d[0]), np.arctan2(-d[2], np.hypot(d[0], d[1])), np.arccos(d[0])


@pytest.mark.parametrize("seed", range(20))
def test_target_reading_matches_scipy(seed):
    rng = np.random.default_rng(seed)
    rotvec = rng.normal(size=3) * (1e-5 if seed == 0 else 1.5)  # seed 0: the small-angle series
    x, target = rng.normal(size=3) * 5, rng.normal(size=3) * 5
    assert_allclose(
        target_reading(rotvec.tolist(), x.tolist(), target.tolist()),
        reference_reading(rotvec, x, target),
        rtol=1e-12,
        atol=1e-12,
    )
    R = Rotation.from_rotvec(rotvec).as_matrix()
    assert_allclose(to_body(rotvec.tolist(), target.tolist()), R.T @ target, rtol=1e-12, atol=1e-12)


def test_angles_reconstruct_direction():
    """d = Rz(yaw) Ry(pitch) e_x, and off_axis is the angle to the nose."""
    rng = np.random.default_rng(3)
    for _ in range(50):
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        yaw, pitch, off = direction_angles(*d)
        rebuilt = Rotation.from_euler("ZY", [yaw, pitch]).apply([1.0, 0.0, 0.0])
        assert_allclose(rebuilt, d, atol=1e-12)
        assert off == pytest.approx(math.acos(d[0]), abs=1e-12)


def test_sign_conventions():
    # beacon to the left (+y) -> positive yaw; above (-z is "up" for positive pitch)
    assert direction_angles(0.0, 1.0, 0.0)[0] == pytest.approx(math.pi / 2)
    assert direction_angles(0.0, 0.0, -1.0)[1] == pytest.approx(math.pi / 2)
    assert direction_angles(1.0, 0.0, 0.0) == (0.0, 0.0, 0.0)
    # a rotation of the body by +30 deg about z turns a beacon on +x to yaw -30 deg
    dist, yaw, pitch, off = target_reading([0, 0, math.radians(30)], [0, 0, 0], [2, 0, 0])
    assert (dist, math.degrees(yaw), pitch) == pytest.approx((2.0, -30.0, 0.0))
    assert target_reading([0, 0, 0], [1, 1, 1], [1, 1, 1]) == (0.0, 0.0, 0.0, 0.0)


@pytest.mark.parametrize("seed", range(5))
def test_plane_angles_match_scipy(seed):
    """``planes``: the pitch is the angle in the body's x-z plane, as the yaw is in its x-y plane."""
    rng = np.random.default_rng(seed)
    rotvec, x, target = rng.normal(size=3) * 1.5, rng.normal(size=3) * 5, rng.normal(size=3) * 5
    R = Rotation.from_rotvec(rotvec).as_matrix()
    w = target - x
    d = R.T @ (w / np.linalg.norm(w))
    dist, yaw, pitch, off = target_reading(rotvec.tolist(), x.tolist(), target.tolist(), planes=True)
    assert_allclose(
        [dist, yaw, pitch, off],
        [np.linalg.norm(w), np.arctan2(d[1], d[0]), np.arctan2(-d[2], d[0]), np.arccos(d[0])],
        rtol=1e-12,
        atol=1e-12,
    )
    assert_allclose(direction_angles(*d, planes=True), (yaw, pitch, off), atol=1e-12)


def test_plane_angles_are_small_only_ahead():
    """Behind the robot the Euler pitch is 0 and the plane pitch ±π; near the nose they agree."""
    behind = (-1.0, 0.0, -1e-9)
    assert direction_angles(*behind)[1] == pytest.approx(0.0, abs=1e-8)
    assert abs(direction_angles(*behind, planes=True)[1]) == pytest.approx(math.pi)
    d = np.array([1.0, 0.01, -0.02])
    d /= np.linalg.norm(d)
    assert direction_angles(*d, planes=True) == pytest.approx(direction_angles(*d), abs=1e-5)


def test_noise_statistics():
    suite = SensorSuite([SensorGroup("distance", 1, "m", noise=0.5), SensorGroup("angles", 3, "rad", noise=0.02)])
    rng = np.random.default_rng(42)
    clean = np.array([3.0, 0.1, -0.2, 0.3])
    err = np.array([suite.read(clean, rng) - clean for _ in range(10_000)])
    sigma = np.array([0.5, 0.02, 0.02, 0.02])
    assert np.all(np.abs(err.mean(axis=0)) < 0.05 * sigma)
    assert_allclose(err.std(axis=0), sigma, rtol=0.05)


def test_noise_free_is_exact():
    suite = SensorSuite([SensorGroup("distance", 1, "m"), SensorGroup("angles", 3, "rad")])
    clean = np.array([3.0, 0.1, -0.2, 0.3])
    assert np.array_equal(suite.read(clean, np.random.default_rng(0)), clean)


def test_dropout_holds_last_value_with_its_probability():
    p = 0.3
    suite = SensorSuite([SensorGroup("distance", 1, "m", dropout=p), SensorGroup("angles", 3, "rad")])
    rng = np.random.default_rng(7)
    n, held = 10_000, 0
    first = suite.read(np.array([0.0, 0.0, 0.0, 0.0]), rng)
    assert np.array_equal(first, np.zeros(4)), "the first reading has nothing to hold"
    for k in range(1, n + 1):
        prev = suite.held.copy()
        out = suite.read(np.array([float(k), k + 0.1, k + 0.2, k + 0.3]), rng)
        assert np.all(np.isfinite(out))
        assert np.array_equal(out[1:], [k + 0.1, k + 0.2, k + 0.3]), "angles never drop"
        if out[0] != k:
            held += 1
            assert out[0] == prev[0], "a dropped group repeats its last reading"
    assert held / n == pytest.approx(p, abs=4 * math.sqrt(p * (1 - p) / n))


def test_same_seed_same_readings():
    groups = [
        SensorGroup("distance", 1, "m", noise=0.1, dropout=0.2),
        SensorGroup("angles", 3, "rad", noise=0.01, dropout=0.1),
    ]
    a, b = SensorSuite(groups), SensorSuite(groups)
    ra, rb = np.random.default_rng(5), np.random.default_rng(5)
    for k in range(100):
        clean = np.full(4, float(k))
        assert np.array_equal(a.read(clean, ra), b.read(clean, rb))
