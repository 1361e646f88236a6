"""plant.robot: the Exudyn slave against analytic solutions, state, reset, determinism."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from astrobaby.cosim.errors import SlaveError
from astrobaby.cosim.registry import factory
from astrobaby.cosim.slave import StepStatus
from astrobaby.cosim.testing import check_slave
from astrobaby.plant.robot import ExudynRobot, exudyn_robot

DT = 0.01


def make(**parameters) -> ExudynRobot:
    robot = exudyn_robot("robot", parameters)
    robot.setup(0.0)
    return robot


def run(robot, n, thrust=None, t0=0.0, names=("position",)):
    out = []
    for k in range(n):
        if thrust is not None:
            robot.set({"thrust": thrust})
        assert robot.step(t0 + k * DT, DT) is StepStatus.OK
        out.append(robot.get(list(names)))
    return out


@pytest.fixture
def robot():
    r = make()
    yield r
    r.terminate()


def test_registered_and_conforms():
    assert factory("exudyn-robot") is exudyn_robot
    check_slave(
        lambda: exudyn_robot("robot", {"sensors": {"distance": {"noise": 0.1, "dropout": 0.2}}}),
        inputs={"thrust": np.array([1.0, 0.2, -0.3, 0.5])},
        random_outputs=("sensors",),
    )


def test_variables_before_setup():
    r = exudyn_robot("robot", {"layout": "omni"})
    names = {v.name: v for v in r.variables()}
    assert names["thrust"].shape == (6,) and names["thrust"].causality == "input"
    assert names["sensors"].shape == (4,) and names["distance"].shape == ()
    assert names["start_position"].causality == "parameter"
    assert r._model is None, "the Exudyn model is built in setup, not in the constructor"


def test_constant_torque_about_principal_axis(robot):
    """angle = 1/2 (tau / I) t^2 about body z (yaw couple, Izz = 2.5)."""
    run(robot, 200, thrust=[0.0, 0.0, 0.0, 1.0])
    angle = robot.get(["rotation"])[0]
    expected = 0.5 * (0.2 / 2.5) * 2.0**2
    assert abs(angle[2] / expected - 1.0) < 1e-6
    assert_allclose(angle[:2], 0.0, atol=1e-14)
    assert_allclose(robot.get(["torque"])[0], [0.0, 0.0, 0.2])


def test_constant_world_force():
    """x = 1/2 (F / m) t^2 with a constant world force (also under rotation)."""
    r = make(start_angular_velocity=(0.3, -0.2, 0.5))
    r.set({"external_force": [1.5, -0.5, 0.25]})
    run(r, 200)
    x = r.get(["position"])[0]
    expected = 0.5 * np.array([1.5, -0.5, 0.25]) / 10.0 * 2.0**2
    assert np.all(np.abs(x / expected - 1.0) < 1e-6)
    r.terminate()


def test_persistent_solver_takes_substeps(robot):
    run(robot, 3)
    it = robot._model.solver.it
    assert it.currentStepIndex == robot.params.substeps + 1
    assert it.currentTime == pytest.approx(3 * DT, abs=1e-12)
    assert it.currentStepSize == pytest.approx(DT / robot.params.substeps)


def test_torque_free_spin_conserves_momentum_and_energy():
    """Asymmetric body, non-principal spin: world angular momentum and energy over 100 s."""
    J = np.array([1.0, 2.0, 2.5])
    w0 = np.array([0.3, 1.0, 0.2])  # near the unstable intermediate axis: a tumbling motion
    r = make(start_angular_velocity=tuple(w0), substeps=5)

    def momentum_energy():
        rot, w = r.get(["rotation", "angular_velocity"])
        return Rotation.from_rotvec(rot).apply(J * w), 0.5 * w @ (J * w)

    L0, E0 = momentum_energy()
    history = run(r, 10_000, names=("angular_velocity",))
    L1, E1 = momentum_energy()
    assert np.linalg.norm(L1 - L0) / np.linalg.norm(L0) < 1e-8
    assert abs(E1 - E0) / E0 < 1e-8
    assert np.ptp([h[0][1] for h in history]) > 1.0, "the body really tumbles"
    r.terminate()


def test_sub_layout_main_pushes_along_nose(robot):
    run(robot, 100, thrust=[1.0, 0.0, 0.0, 0.0])
    x, rot, F, T = robot.get(["position", "rotation", "force", "torque"])
    assert x[0] == pytest.approx(0.5 * 2.0 / 10.0 * 1.0**2, rel=1e-9)
    assert_allclose(x[1:], 0.0, atol=1e-15)
    assert_allclose(rot, 0.0, atol=1e-15)
    assert_allclose(F, [2.0, 0.0, 0.0]) and np.array_equal(T, np.zeros(3))


def test_commands_are_clipped(robot):
    robot.set({"thrust": [-3.0, 5.0, -5.0, 0.5]})
    robot.step(0.0, DT)
    F, T = robot.get(["force", "torque"])
    assert_allclose(F, 0.0) and assert_allclose(T, [0.2, -0.2, 0.1]) is None


def test_the_steps_with_a_clipped_command_are_counted_per_channel(robot):
    assert robot.summary() == {"commands_clipped": {"main": 0, "roll": 0, "pitch": 0, "yaw": 0}}
    run(robot, 3, thrust=np.array([-3.0, 5.0, -1.0, 0.5]))  # -1.0: at the bound, not clipped
    state = robot.get_state()
    run(robot, 2, thrust=[0.0, 1.0, -1.0, 0.5], t0=3 * DT)
    robot.set_state(state)  # the clipped command of the state is back, and held
    robot.step(3 * DT, DT)
    assert robot.summary() == {"commands_clipped": {"main": 4, "roll": 4, "pitch": 0, "yaw": 0}}
    robot.set({"thrust": np.array([np.nan, 0.0, 0.0, 2.0])})  # NaN is not clipped (the step refuses it)
    assert robot._clipped == [False, False, False, True]


def test_sensors_equal_independent_geometry():
    r = make(
        start_position=(1.0, -2.0, 0.5),
        start_rotation=(0.2, -0.4, 0.9),
        start_angular_velocity=(0.1, 0.3, -0.2),
        start_velocity=(0.2, 0.1, -0.1),
        beacon={"position": (8.0, 3.0, -2.0)},
        sensors={"rates": {"enabled": True}, "velocity": {"enabled": True}},
    )
    run(r, 50, thrust=[0.5, 0.1, -0.1, 0.2])
    sensors, x, v, rot, w, b = r.get(["sensors", "position", "velocity", "rotation", "angular_velocity", "beacon"])
    R = Rotation.from_rotvec(rot).as_matrix()
    d = R.T @ (b - x)
    dist = np.linalg.norm(d)
    d /= dist
    expected = [dist, np.arctan2(d[1], d[0]), np.arctan2(-d[2], np.hypot(d[0], d[1])), np.arccos(d[0]), *w, *(R.T @ v)]
    assert_allclose(sensors, expected, rtol=1e-12, atol=1e-12)
    assert r.get(["distance"])[0] == sensors[0]
    assert_allclose(r.get(["angles"])[0], sensors[1:4], rtol=0, atol=0)
    r.terminate()


def test_plane_angle_convention_reaches_the_sensor_vector():
    r = make(
        start_rotation=(0.2, -0.4, 2.9),
        beacon={"position": (-8.0, 3.0, -2.0)},
        sensors={"off_axis": False, "angle_convention": "planes"},
    )
    run(r, 5, thrust=[0.0, 0.1, -0.1, 0.2])
    sensors, x, rot, b = r.get(["sensors", "position", "rotation", "beacon"])
    d = Rotation.from_rotvec(rot).as_matrix().T @ (b - x)
    assert_allclose(
        sensors, [np.linalg.norm(d), np.arctan2(d[1], d[0]), np.arctan2(-d[2], d[0])], rtol=1e-12, atol=1e-12
    )
    r.terminate()


def test_noise_only_in_sensors_and_repeated_get_is_stable():
    r = make(sensors={"distance": {"noise": 0.1}, "angles": {"noise": 0.01}})
    run(r, 3)
    a, b = r.get(["sensors", "distance"]), r.get(["sensors", "distance"])
    assert np.array_equal(a[0], b[0])
    assert a[0][0] != a[1] and a[1] == pytest.approx(10.0)
    r.terminate()


def test_state_round_trip_is_bit_exact():
    params = dict(
        start_angular_velocity=(0.4, -0.7, 0.3),
        sensors={"distance": {"noise": 0.1, "dropout": 0.3}, "angles": {"noise": 0.01, "dropout": 0.2}},
        obstacles=[{"center": (3.0, 0.0, 0.0), "radius": 0.5}],
    )
    names = [
        "sensors",
        "position",
        "velocity",
        "rotation",
        "angular_velocity",
        "collisions",
        "force",
        "torque",
        "distance",
        "angles",
        "beacon",
    ]
    r = make(**params)
    run(r, 30, thrust=[1.0, 0.1, 0.2, -0.3])
    state = r.get_state()
    now = r.get(names)
    ahead = run(r, 40, thrust=[0.8, -0.1, 0.3, 0.1], t0=0.3, names=names)
    r.set_state(state)
    assert all(np.array_equal(a, b) for a, b in zip(r.get(names), now))
    again = run(r, 40, thrust=[0.8, -0.1, 0.3, 0.1], t0=0.3, names=names)
    for k, (a, b) in enumerate(zip(ahead, again)):
        for n, x, y in zip(names, a, b):
            assert np.array_equal(x, y), f"step {k}: {n} differs after set_state"
    # into a fresh slave too
    other = make(**params)
    other.set_state(state)
    assert all(
        np.array_equal(x, y)
        for x, y in zip(run(other, 40, thrust=[0.8, -0.1, 0.3, 0.1], t0=0.3, names=names)[-1], ahead[-1])
    )
    r.terminate()
    other.terminate()


def test_determinism_same_seed():
    params = dict(
        seed=11, sensors={"distance": {"noise": 0.2, "dropout": 0.1}, "angles": {"noise": 0.05, "dropout": 0.1}}
    )
    rng = np.random.default_rng(0)
    commands = rng.uniform([0, -1, -1, -1], [1, 1, 1, 1], size=(200, 4))
    traces = []
    for _ in range(2):
        r = make(**params)
        trace = []
        for k, u in enumerate(commands):
            r.set({"thrust": u})
            r.step(k * DT, DT)
            trace.append(r.get(["sensors", "position", "rotation"]))
        traces.append(trace)
        r.terminate()
    for k, (a, b) in enumerate(zip(*traces)):
        assert all(np.array_equal(x, y) for x, y in zip(a, b)), f"runs differ at step {k}"


def test_reset_uses_new_start_values_without_rebuilding():
    r = make(start_position=(1.0, 0.0, 0.0))
    model, solver = r._model.mbs, r._model.solver
    run(r, 20, thrust=[1.0, 0.0, 0.3, 0.0])
    r.set({"start_position": [0.0, 2.0, 0.0], "start_rotation": [0.0, 0.0, 0.5], "beacon_position": [5.0, 5.0, 0.0]})
    assert_allclose(r.get(["position"])[0][1], 0.0), "start values wait for reset"
    r.reset(1.0)
    x, rot, b, c = r.get(["position", "rotation", "beacon", "collisions"])
    assert np.array_equal(x, [0.0, 2.0, 0.0]) and np.array_equal(rot, [0.0, 0.0, 0.5])
    assert np.array_equal(b, [5.0, 5.0, 0.0]) and c == 0.0
    assert r._model.mbs is model and r._model.solver is solver
    # the same trajectory as a fresh robot started with those values
    fresh = make(start_position=(0.0, 2.0, 0.0), start_rotation=(0.0, 0.0, 0.5), beacon={"position": (5.0, 5.0, 0.0)})
    a = run(r, 20, thrust=[1.0, 0.0, 0.3, 0.0], t0=1.0, names=("position", "distance"))
    b = run(fresh, 20, thrust=[1.0, 0.0, 0.3, 0.0], names=("position", "distance"))
    assert all(np.array_equal(x[0], y[0]) and x[1] == y[1] for x, y in zip(a, b))
    r.terminate()
    fresh.terminate()


def test_nan_raises_slave_error_naming_the_slave(robot):
    robot.set({"thrust": np.array([np.nan, 0.0, 0.0, 0.0])})
    with pytest.raises(SlaveError, match="robot"):
        robot.step(0.0, DT)


def test_bad_set_calls(robot):
    with pytest.raises(SlaveError, match="no input"):
        robot.set({"thrustt": [0, 0, 0, 0]})
    with pytest.raises(SlaveError, match="output"):
        robot.set({"position": [0, 0, 0]})
    with pytest.raises(ValueError, match=r"shape \(4,\)"):
        robot.set({"thrust": [0, 0, 0]})


def test_reset_keeps_the_noise_running_and_stays_reproducible():
    def episodes(seed):
        r = make(seed=seed, sensors={"distance": {"noise": 0.1}})
        first = run(r, 5, names=("sensors", "distance"))
        r.reset(0.0)
        second = run(r, 5, names=("sensors", "distance"))
        r.terminate()
        return first, second

    first, second = episodes(4)
    assert [a[1] for a in first] == [b[1] for b in second]  # same geometry
    assert not np.array_equal(first[-1][0], second[-1][0])  # fresh noise
    again = episodes(4)
    assert all(np.array_equal(a[0], b[0]) for a, b in zip(first + second, again[0] + again[1]))
