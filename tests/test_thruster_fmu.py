"""fmus/thruster: the C plant FMU (FMI 2.0 and 3.0) -- validity, agreement with the Exudyn
plant, FMU state and reset, the learner against it, and bad input."""

import csv
import json
import math

import numpy as np
import pytest
from fmpy.validation import validate_fmu
from policies import random_policy
from scipy.spatial.transform import Rotation
from test_learner import assert_reaches_the_beacon

from astrobaby.cosim.cli import main
from astrobaby.cosim.fmu import FmuParams, open_slave
from astrobaby.cosim.run import run_scenario
from astrobaby.cosim.scenario import scenario_from_text
from astrobaby.cosim.testing import check_slave
from astrobaby.plant.robot import exudyn_robot

STEP, SUBSTEPS, STOP = 0.05, 5, 20.0
STARTS = {
    "start_position": [1.0, -2.0, 0.5],
    "start_rotation": [0.4, -0.3, 0.9],
    "start_velocity": [0.2, 0.1, -0.1],
    "start_angular_velocity": [0.3, -0.2, 0.4],
}
BEACON = [8.0, 3.0, -2.0]


def fmu_path(root, fmi, variant=None):
    return root / "fmus" / "build" / f"AstroBabyThruster{'_' + variant if variant else ''}-fmi{fmi}.fmu"


def read_signals(out):
    with open(out / "signals.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def thrust_schedule(seed=6):
    """Random piecewise-constant thrust, a new command every second, beyond the ranges (clipping)."""
    rng = np.random.default_rng(seed)
    times = [float(t) for t in np.arange(0.0, STOP, 1.0)]
    rows = [[float(rng.uniform(-0.3, 1.3)), *map(float, rng.uniform(-1.3, 1.3, 3))] for _ in times]
    return times, rows


def open_loop(plant_yaml: str, out):
    times, rows = thrust_schedule()
    text = f"""
name: agreement
step: {STEP}
stop: {{time: {STOP}}}
order: [sched, plant]
components:
  sched: {{type: schedule, parameters: {{time: {json.dumps(times)}, signals: {{u: {json.dumps(rows)}}}}}}}
  plant: {plant_yaml}
connections:
  - plant.thrust <- sched.u
record: [plant.position, plant.velocity, plant.rotation, plant.angular_velocity, plant.sensors, plant.t_optimal]
"""
    run_scenario(scenario_from_text(text), out, progress=False)
    return read_signals(out)


@pytest.fixture(scope="module")
def runs(thruster_root, tmp_path_factory):
    """The same 20 s random thrust run on the Exudyn plant and on both FMUs."""
    tmp = tmp_path_factory.mktemp("agreement")
    robot = dict(
        STARTS,
        mass=10.0,
        inertia=[1.0, 2.0, 2.5],
        substeps=SUBSTEPS,
        beacon={"position": BEACON},
        sensors={"off_axis": False},
    )
    out = {"exudyn": open_loop(f"{{type: exudyn-robot, parameters: {json.dumps(robot)}}}", tmp / "exudyn")}
    start = dict(STARTS, substeps=SUBSTEPS, beacon_position=BEACON)
    for fmi in (2, 3):
        plant = {"type": "fmu", "parameters": {"fmu": str(fmu_path(thruster_root, fmi)), "start": start}}
        out[fmi] = open_loop(json.dumps(plant), tmp / f"fmi{fmi}")
    return out


def rotations(signals):
    return Rotation.from_rotvec(np.column_stack([signals[f"plant.rotation[{k}]"] for k in range(3)]))


@pytest.mark.parametrize("fmi", [2, 3])
def test_the_build_passes_fmpy_validate(thruster_root, fmi):
    assert validate_fmu(str(fmu_path(thruster_root, fmi))) == []


@pytest.mark.parametrize("fmi", [2, 3])
def test_a_random_thrust_run_agrees_with_the_exudyn_plant(runs, fmi):
    ex, fm = runs["exudyn"], runs[fmi]
    assert np.array_equal(ex["time"], fm["time"]) and len(ex["time"]) == round(STOP / STEP) + 1
    moved = max(np.ptp(ex[f"plant.position[{k}]"]) for k in range(3))
    turned = rotations(ex)[0].inv() * rotations(ex)
    assert moved > 2.0 and turned.magnitude().max() > 2.0  # the run is not a trivial one
    for k in range(3):
        assert np.abs(ex[f"plant.position[{k}]"] - fm[f"plant.position[{k}]"]).max() < 1e-6
    assert np.abs(ex["plant.sensors[0]"] - fm["plant.sensors[0]"]).max() < 1e-6  # distance, m
    for k in (1, 2):  # yaw, pitch, rad
        d = np.angle(np.exp(1j * (ex[f"plant.sensors[{k}]"] - fm[f"plant.sensors[{k}]"])))
        assert np.abs(d).max() < 1e-6
    # Exudyn's rotation vector runs on continuously (norm up to 2 pi), the FMU's has norm <= pi:
    # the same rotations, compared as rotations
    assert (rotations(ex).inv() * rotations(fm)).magnitude().max() < 1e-6
    assert np.linalg.norm(np.column_stack([fm[f"plant.rotation[{k}]"] for k in range(3)]), axis=1).max() <= math.pi
    assert fm["plant.t_optimal"][0] == pytest.approx(ex["plant.t_optimal"][0], rel=1e-12)


def test_fmi2_scalars_and_fmi3_arrays_give_identical_runs(runs):
    assert runs[2].keys() == runs[3].keys()
    for name in runs[2]:
        assert np.array_equal(runs[2][name], runs[3][name]), name


@pytest.mark.parametrize("fmi", [2, 3])
def test_the_fmu_is_a_slave(thruster_root, fmi):
    params = FmuParams(fmu=str(fmu_path(thruster_root, fmi)), start=dict(STARTS, beacon_position=BEACON))
    check_slave(lambda: open_slave("plant", params), inputs={"thrust": np.array([0.7, 0.2, -0.4, 0.9])})


@pytest.mark.parametrize("fmi", [2, 3])
def test_fmi2_scalars_are_declared_as_the_vectors_fmi3_has(thruster_root, fmi):
    slave = open_slave("plant", FmuParams(fmu=str(fmu_path(thruster_root, fmi))))
    try:
        shapes = {v.name: (v.causality, v.shape) for v in slave.variables()}
    finally:
        slave.terminate()
    assert shapes["thrust"] == ("input", (4,))
    assert shapes["sensors"] == ("output", (3,)) and shapes["position"] == ("output", (3,))
    assert shapes["start_rotation"] == ("parameter", (3,)) and shapes["mass"] == ("parameter", ())
    assert not any("[" in name for name in shapes)


@pytest.mark.parametrize("fmi", [2, 3])
def test_fmu_state_restores_exactly_and_reset_takes_the_new_start_values(thruster_root, fmi):
    slave = open_slave("plant", FmuParams(fmu=str(fmu_path(thruster_root, fmi)), start={"substeps": 3}))
    names = ["position", "rotation", "angular_velocity", "sensors", "t_optimal"]
    try:
        slave.setup(0.0)
        slave.set({"thrust": np.array([1.0, 0.3, -0.5, 0.8])})
        for n in range(10):
            slave.step(n * 0.1, 0.1)
        state = slave.get_state()
        for n in range(10, 15):
            slave.step(n * 0.1, 0.1)
        after = slave.get(names)
        slave.set_state(state)
        for n in range(10, 15):
            slave.step(n * 0.1, 0.1)
        for a, b in zip(after, slave.get(names)):
            assert np.array_equal(a, b)
        new = {
            "start_position": np.array([3.0, -1.0, 2.0]),
            "start_rotation": np.array([0.0, 0.5, -1.0]),
            "start_velocity": np.zeros(3),
            "start_angular_velocity": np.array([0.0, 0.0, 0.1]),
            "beacon_position": np.array([-4.0, 6.0, 1.0]),
        }
        slave.set(new)
        slave.reset(5.0)
        position, rotation, omega, sensors, t_opt = slave.get(names)
        assert np.array_equal(position, new["start_position"])
        assert np.abs(rotation - new["start_rotation"]).max() < 1e-15
        assert np.array_equal(omega, new["start_angular_velocity"])
        slave.step(5.0, 0.1)  # the clock restarted at 5 s
    finally:
        slave.terminate()
    robot = exudyn_robot(
        "robot",
        {k: v.tolist() for k, v in new.items() if k != "beacon_position"}
        | {"beacon": {"position": new["beacon_position"].tolist()}, "substeps": 3, "sensors": {"off_axis": False}},
    )
    robot.setup(5.0)
    try:
        ex_sensors, ex_t_opt = robot.get(["sensors", "t_optimal"])
    finally:
        robot.terminate()
    assert np.abs(sensors - ex_sensors).max() < 1e-12 and t_opt == pytest.approx(ex_t_opt, rel=1e-12)


# -- the learner against the C plant (issue 6, point 3) ---------------------------------------


@pytest.mark.parametrize("fmi", [2, 3])
def test_in_the_plane_the_learner_reaches_the_beacon_of_the_c_plant_in_most_episodes(thruster_root, tmp_path, fmi):
    """thruster_fmu2/3.yaml, the planar protocol: over the last two thirds of the episodes the learner
    reaches the beacon in at least half of them, three times as often as a random policy (one seed;
    24 000 of the scenario's 30 000 steps, and 12 000 for the random policy, whose rate does not
    grow, to keep the test near 35 s; measured 0.92 with FMI 3.0, seed 2 0.72)."""
    scenario = thruster_root / "scenarios" / f"thruster_fmu{fmi}.yaml"
    assert main(["run", str(scenario), "-o", str(tmp_path / "learned"), "--no-progress", "--steps", "24000"]) == 0
    random_scenario = scenario.with_name(f"thruster_fmu{fmi}_random.yaml")
    random_scenario.write_text(random_policy(scenario.read_text()))
    assert main(["run", str(random_scenario), "-o", str(tmp_path / "random"), "--no-progress", "--steps", "12000"]) == 0
    assert_reaches_the_beacon(tmp_path / "learned", tmp_path / "random")


def test_the_fmi2_and_fmi3_scenarios_run_the_same_episodes(thruster_root, tmp_path):
    for fmi in (2, 3):
        scenario = thruster_root / "scenarios" / f"thruster_fmu{fmi}.yaml"
        assert main(["run", str(scenario), "-o", str(tmp_path / str(fmi)), "--no-progress", "--steps", "3000"]) == 0
    episodes = [(tmp_path / str(fmi) / "episodes.csv").read_text() for fmi in (2, 3)]
    assert episodes[0] == episodes[1] and episodes[0].count("\n") > 5


# -- bad input ------------------------------------------------------------------------------


def one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert err.startswith("astrobaby: error: ") and "\n" not in err and "Traceback" not in err, err
    return err


def variant(thruster_root, fmi, old, new, name="bad.yaml"):
    text = (thruster_root / "scenarios" / f"thruster_fmu{fmi}.yaml").read_text()
    assert old in text
    path = thruster_root / "scenarios" / f"{fmi}_{name}"
    path.write_text(text.replace(old, new))
    return path


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize(
    "old, new, message",
    [
        (
            "plant.thrust[3] <- learner.action[1]",
            "plant.throttle <- learner.action[1]",
            "plant has no variable 'throttle'",
        ),
        (
            "plant.thrust[3] <- learner.action[1]",
            "plant.thrust[4] <- learner.action[1]",
            "plant.thrust[4] is out of range",
        ),
        (
            "  - plant.thrust[0] <- learner.action[0]\n  - plant.thrust[3] <- learner.action[1]",
            "  - plant.thrust <- learner.action",
            "shapes (4,) and (2,) differ",
        ),
        ("learner.percept <- plant.sensors", "learner.percept <- plant.velocity[0]", "shapes (3,) and () differ"),
    ],
)
def test_connections_that_do_not_match_the_fmu_variables_are_one_line(thruster_root, capsys, fmi, old, new, message):
    assert main(["validate", str(variant(thruster_root, fmi, old, new))]) == 2
    err = one_line_error(capsys)
    assert message in err and "_bad.yaml:" in err, err


@pytest.mark.parametrize("fmi", [2, 3])
def test_an_fmu_that_cannot_reset_is_one_line_and_the_run_says_so(thruster_root, tmp_path, capsys, fmi):
    path = variant(thruster_root, fmi, f"AstroBabyThruster-fmi{fmi}.fmu", f"AstroBabyThruster_no_reset-fmi{fmi}.fmu")
    assert main(["run", str(path), "-o", str(tmp_path), "--no-progress"]) == 2
    err = one_line_error(capsys)
    assert "cannot reset" in err and f"fmi{fmi}Reset() is not supported" in err, err
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["status"] == "error" and "cannot reset" in summary["error"]


@pytest.mark.parametrize("fmi", [2, 3])
def test_a_start_vector_of_the_wrong_length_is_one_line(thruster_root, capsys, fmi):
    path = variant(thruster_root, fmi, "inertia: [1.0, 2.0, 2.0]", "inertia: [1.0, 2.0]")
    assert main(["validate", str(path)]) == 2
    err = one_line_error(capsys)
    assert "components.plant.parameters.start.inertia" in err and "3" in err, err


@pytest.mark.parametrize("fmi", [2, 3])
def test_a_bad_plant_parameter_is_one_line_from_the_fmu(thruster_root, capsys, tmp_path, fmi):
    path = variant(thruster_root, fmi, "start: {mass: 10.0,", "start: {mass: -1.0,")
    assert main(["run", str(path), "-o", str(tmp_path), "--no-progress"]) == 2
    err = one_line_error(capsys)
    assert "initialization failed" in err and "mass must be > 0, got -1" in err, err


def test_a_missing_fmu_says_how_to_build_it(capsys, root, tmp_path):
    (tmp_path / "scenarios").mkdir()  # a tree where nothing was built
    scenario = tmp_path / "scenarios" / "thruster_fmu3.yaml"
    scenario.write_text((root / "scenarios" / "thruster_fmu3.yaml").read_text())
    assert main(["validate", str(scenario)]) == 2
    err = one_line_error(capsys)
    assert "AstroBabyThruster-fmi3.fmu: no such file; build it first: python fmus/thruster/build.py" in err, err
