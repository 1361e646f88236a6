"""`astrobaby export plant|controller`: components as FMI 2.0 co-simulation FMUs (pythonfmu).

The plant FMU runs the same code as the native plant, so through our master, next to it, on
the same thrust schedule its outputs are bit-equal; it passes fmpy's validation; its state
round-trips (also serialized).  Bad input: one line, exit code 2."""

import re
import sqlite3
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pytest
import yaml
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from astrobaby.cosim.cli import main
from astrobaby.cosim.execution import Execution
from astrobaby.cosim.fmu import fmu as fmu_slave
from astrobaby.cosim.scenario import component_seed, scenario_from_text
from astrobaby.cosim.testing import check_slave

ROOT = Path(__file__).resolve().parent.parent
PLANAR = ROOT / "scenarios" / "beacon_planar.yaml"
WATCHED = ["sensors", "position", "velocity", "rotation", "angular_velocity", "distance", "t_optimal"]


@pytest.fixture(scope="module")
def plant_fmu(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("export") / "AstroBabyPlant.fmu"
    assert main(["export", "plant", str(PLANAR), "-o", str(out)]) == 0
    return out


def test_an_export_after_a_pythonfmu_fmu_ran_in_this_process_still_carries_its_binaries(
    plant_fmu, tmp_path, monkeypatch, capsys
):
    """A pythonfmu FMU's slave imports the pythonfmu copy in its resources (no binaries) when
    pythonfmu is not imported yet; an export made after it in the same process (a test session, a
    notebook) once built an FMU without binaries.  The master imports the installed one first; an
    FMU loaded by bare fmpy before that makes the export refuse, in one line."""
    import sys
    import zipfile

    import fmpy

    def fresh():  # as in a new process: no pythonfmu imported (nor our module built on it)
        ours = ("astrobaby.cosim.pyfmu", "astrobaby_fmu")  # the FMUs' entry module, made by earlier exports
        for name in [n for n in sys.modules if n.split(".")[0] == "pythonfmu" or n in ours]:
            monkeypatch.delitem(sys.modules, name)

    fresh()
    slave = fmu_slave("p", {"fmu": str(plant_fmu)})
    slave.setup(0.0)
    try:
        assert main(["export", "plant", str(PLANAR), "-o", str(tmp_path / "again.fmu")]) == 0
    finally:
        slave.terminate()
    names = zipfile.ZipFile(tmp_path / "again.fmu").namelist()
    assert f"binaries/{fmpy.platform}/AstroBabyPlant.so" in names

    fresh()
    unzipped = fmpy.extract(str(plant_fmu))
    md = fmpy.read_model_description(str(plant_fmu))
    bare = fmpy.fmi2.FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="AstroBabyPlant")
    bare.instantiate()
    try:
        capsys.readouterr()
        assert main(["export", "plant", str(PLANAR), "-o", str(tmp_path / "refused.fmu")]) == 2
    finally:
        bare.terminate()
        bare.freeInstance()
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "export in a fresh process" in err, err
    assert not (tmp_path / "refused.fmu").exists()


def scalars(names_shapes):
    return [f"{n}[{k}]" if shape else n for n, shape in names_shapes for k in range(shape or 1)]


def test_the_plant_fmu_passes_fmpy_validation_with_a_complete_model_structure(plant_fmu):
    assert validate_fmu(str(plant_fmu)) == []
    md = read_model_description(str(plant_fmu))
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    assert [u.variable.name for u in md.initialUnknowns] == [v.name for v in outputs]
    assert all(u.dependencies == [] for u in md.outputs)  # no output depends on an input directly
    names = {v.name: v for v in md.modelVariables}
    assert {"thrust[0]", "thrust[1]", "external_force[2]", "sensors[2]", "distance"} <= set(names)
    assert names["mass"].causality == "parameter" and float(names["mass"].start) == 10.0
    assert int(names["seed"].start) == component_seed(1, "robot")  # the seed the scenario runs it with
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate


def test_without_the_fix_pythonfmu_s_model_description_would_not_validate(plant_fmu, tmp_path):
    """The post-processing is what makes it valid: drop InitialUnknowns and fmpy complains."""
    broken = tmp_path / "broken.fmu"
    with zipfile.ZipFile(plant_fmu) as src, zipfile.ZipFile(broken, "w") as dst:
        for info in src.infolist():
            data = src.read(info.filename)
            if info.filename == "modelDescription.xml":
                root = ET.fromstring(data)
                structure = root.find("ModelStructure")
                structure.remove(structure.find("InitialUnknowns"))
                data = ET.tostring(root, encoding="UTF-8", xml_declaration=True)
            dst.writestr(info, data)
    assert any("InitialUnknowns" in p or "initial unknown" in p.lower() for p in validate_fmu(str(broken)))


def side_by_side(plant_fmu, steps=60):
    """The native robot of beacon_planar and its FMU, one thrust schedule, our master."""
    robot = yaml.safe_load(PLANAR.read_text())["components"]["robot"]
    robot["parameters"]["seed"] = component_seed(1, "robot")
    schedule = {
        "time": [0.0, 2.0, 4.0, 7.0, 9.0],
        "signals": {"u": [[1.0, 0.5], [0.3, -1.0], [0.0, 0.2], [1.0, 1.0], [0.5, -0.4]]},
    }
    scenario = {
        "name": "side_by_side",
        "seed": 1,
        "step": 0.2,
        "stop": {"steps": steps},
        "components": {
            "native": robot,
            "fmu": {"type": "fmu", "parameters": {"fmu": str(plant_fmu)}},
            "sched": {"type": "schedule", "parameters": schedule},
        },
        "connections": ["native.thrust <- sched.u", "fmu.thrust[0] <- sched.u[0]", "fmu.thrust[1] <- sched.u[1]"],
    }
    built = scenario_from_text(yaml.safe_dump(scenario)).build()
    return built, Execution(built.algorithm, 0.2, 0.0, [], [])


def test_through_our_master_the_plant_fmu_gives_the_native_plant_s_outputs_bit_for_bit(plant_fmu):
    built, ex = side_by_side(plant_fmu)
    native, fmu = built.system.slaves["native"], built.system.slaves["fmu"]
    shapes = [(n, native.variable(n).shape[0] if native.variable(n).shape else 0) for n in WATCHED]
    names = scalars(shapes)
    try:
        ex.initialize()
        moved = 0.0
        for n in range(60):
            ex.step()
            a = np.concatenate([np.atleast_1d(x) for x in native.get(WATCHED)])
            b = np.array(fmu.get(names))
            np.testing.assert_array_equal(a, b, err_msg=f"step {n + 1}")
            moved = max(moved, float(np.abs(a[3:6]).max()))
        assert moved > 0.5  # m: the thrust did move the robot
    finally:
        ex.close()


def test_the_plant_fmu_state_round_trips_exactly_also_serialized(plant_fmu):
    built, ex = side_by_side(plant_fmu)
    fmu = built.system.slaves["fmu"]
    names = scalars([("position", 3), ("rotation", 3), ("sensors", 3), ("velocity", 3)])
    try:
        ex.initialize()
        for _ in range(20):
            ex.step()
        state = fmu.get_state()
        raw = fmu._fmu
        blob = raw.serializeFMUstate(raw.getFMUState())
        t = 20 * 0.2
        fmu.set({"thrust[0]": 1.0, "thrust[1]": -1.0})
        first = []
        for k in range(10):
            fmu.step(t + k * 0.2, 0.2)
            first.append(fmu.get(names))
        for restore in (lambda: fmu.set_state(state), lambda: raw.setFMUState(raw.deSerializeFMUstate(blob))):
            restore()
            fmu.set({"thrust[0]": 1.0, "thrust[1]": -1.0})
            again = []
            for k in range(10):
                fmu.step(t + k * 0.2, 0.2)
                again.append(fmu.get(names))
            assert again == first
        assert first[-1] != first[0]
    finally:
        ex.close()


def test_the_plant_fmu_is_a_slave_that_resets_with_new_start_values(plant_fmu):
    inputs = {"thrust[0]": 1.0, "thrust[1]": 0.5}
    check_slave(lambda: fmu_slave("p", {"fmu": str(plant_fmu)}), inputs=inputs, dt=0.2)
    p = fmu_slave("p", {"fmu": str(plant_fmu)})
    p.setup(0.0)
    try:
        p.set({"start_position[0]": 3.0, "beacon_position[1]": 4.0})
        p.reset(0.0)  # fmi2Reset: the model is built anew
        x, beacon = p.get(["position[0]", "beacon[1]"])
        assert (x, beacon) == (3.0, 4.0)
    finally:
        p.terminate()


def test_the_exudyn_model_is_built_at_initialization_not_at_export(plant_fmu, tmp_path, monkeypatch):
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    from astrobaby.plant.model import RigidBodyModel

    built = []
    original = RigidBodyModel.build
    monkeypatch.setattr(RigidBodyModel, "build", lambda self, *a: built.append(a) or original(self, *a))
    assert main(["export", "plant", "-o", str(tmp_path / "p.fmu")]) == 0
    assert built == []  # exporting declares variables only
    md = read_model_description(str(plant_fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(str(plant_fmu))
    fmu = FMU2Slave(
        guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="p"
    )
    fmu.instantiate()
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.setReal([vr["start_position[0]"]], [2.0])
        assert built == []
        fmu.enterInitializationMode()
        assert fmu.getReal([vr["position[0]"]]) == [2.0]  # outputs are computed in initialization mode
        fmu.setReal([vr["start_position[0]"]], [5.0])  # ... and follow what is set there
        fmu.exitInitializationMode()
        assert fmu.getReal([vr["position[0]"]]) == [5.0] and len(built) == 2
        fmu.terminate()
    finally:
        fmu.freeInstance()


def test_parameters_given_on_the_command_line_are_baked_in(tmp_path):
    out = tmp_path / "p.fmu"
    assert main(["export", "plant", "--param", "mass=12.5", "--param", "layout=omni", "-o", str(out)]) == 0
    names = {v.name: v for v in read_model_description(str(out)).modelVariables}
    assert float(names["mass"].start) == 12.5
    assert "thrust[5]" in names and "thrust[6]" not in names  # omni: six channels


def one_line_error(capsys, argv, *words):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("astrobaby: error: ") and err.count("\n") == 1, err
    for w in words:
        assert w in err, err
    return err


def test_bad_plant_input_is_one_line(tmp_path, capsys):
    out = str(tmp_path / "x.fmu")
    no_robot = tmp_path / "no_robot.yaml"
    no_robot.write_text(
        "name: s\nstep: 0.1\nstop: {steps: 1}\ncomponents:\n"
        "  u: {type: schedule, parameters: {time: [0], signals: {u: [[0]]}}}\n"
    )
    one_line_error(capsys, ["export", "plant", str(no_robot), "-o", out], "no component of type exudyn-robot")
    bad = tmp_path / "bad.yaml"
    bad.write_text(PLANAR.read_text().replace("mass: 10.0", "mass: -3"))
    one_line_error(capsys, ["export", "plant", str(bad), "-o", out], "bad.yaml:", "mass", "greater than 0")
    one_line_error(capsys, ["export", "plant", "--param", "mass=-3", "-o", out], "--param mass")
    one_line_error(capsys, ["export", "plant", "--param", "masss=3", "-o", out], "masss", "unknown field")
    one_line_error(capsys, ["export", "plant", "--param", "mass", "-o", out], "NAME=VALUE")
    assert not Path(out).exists()


def test_bad_knowledge_bases_are_one_line(tmp_path, capsys):
    out = str(tmp_path / "c.fmu")
    text = tmp_path / "notes.sqlite"
    text.write_text("not a database")
    one_line_error(capsys, ["export", "controller", "--kb", str(text), "-o", out], "not an astrobaby knowledge base")
    other = tmp_path / "other.sqlite"
    with sqlite3.connect(other) as db:
        db.execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)")
        db.execute("INSERT INTO meta VALUES ('format', 'something-else')")
    one_line_error(capsys, ["export", "controller", "--kb", str(other), "-o", out], "not an astrobaby knowledge base")
    future = tmp_path / "future.sqlite"
    with sqlite3.connect(future) as db:
        db.execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)")
        db.executemany("INSERT INTO meta VALUES (?, ?)", [("format", "astrobaby-kb"), ("version", "99")])
    one_line_error(capsys, ["export", "controller", "--kb", str(future), "-o", out], "version 99 is not supported")
    one_line_error(capsys, ["export", "controller", "--kb", str(tmp_path / "none.sqlite"), "-o", out], "no such file")
    assert not Path(out).exists()


# -- the closed loop under a master that is not ours: libcosim (libcosimpy) -------------------


def libcosim_episode(
    plant: Path, controller: Path, starts: dict, step: float, max_steps: int, radius: float
) -> list[float]:
    """One fresh libcosim execution of plant + controller FMUs: the distance (m) after each step,
    up to the first below ``radius``."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    pv = {v.name: v.valueReference for v in read_model_description(str(plant)).modelVariables}
    cv = {v.name: v.valueReference for v in read_model_description(str(controller)).modelVariables}
    ex = CosimExecution.from_step_size(step_size=round(step * 1e9))
    p = ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(plant), instance_name="robot"))
    c = ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(controller), instance_name="learner"))
    assert min(p, c) >= 0
    for name, value in starts.items():
        assert ex.real_initial_value(slave_index=p, variable_reference=pv[name], value=float(value))
    for dest, source in LOOP:
        (a, va), (b, vb) = [(p, pv[n[6:]]) if n.startswith("robot.") else (c, cv[n[8:]]) for n in (source, dest)]
        assert ex.connect_real_variables(a, va, b, vb) == 0
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer=observer)
    distances = []
    while len(distances) < max_steps and not (distances and distances[-1] < radius):
        assert ex.step(step_count=1)
        distances.append(observer.last_real_values(slave_index=p, variable_references=[pv["distance"]])[0])
    return distances


#: the closed loop of beacon_planar.yaml, element by element (dest, source)
LOOP = (
    [(f"learner.percept[{i}]", f"robot.sensors[{i}]") for i in range(3)]
    + [("learner.goal", "robot.sensors[0]")]
    + [(f"robot.thrust[{j}]", f"learner.action[{j}]") for j in range(2)]
)


def our_episode(
    plant: Path, controller: Path, starts: dict, step: float, max_steps: int, radius: float, algorithm: str
) -> list[float]:
    """The same closed loop under our master (``jacobi``, as libcosim, or ``gauss-seidel``, learner first)."""
    scenario = {
        "name": "loop",
        "step": step,
        "stop": {"steps": max_steps},
        "algorithm": algorithm,
        "components": {
            "robot": {"type": "fmu", "parameters": {"fmu": str(plant), "start": starts}},
            "learner": {"type": "fmu", "parameters": {"fmu": str(controller)}},
        },
        "connections": [f"{d} <- {s}" for d, s in LOOP],
    }
    if algorithm == "gauss-seidel":
        scenario["order"] = ["learner", "robot"]
    built = scenario_from_text(yaml.safe_dump(scenario)).build()
    ex = Execution(built.algorithm, step, 0.0, [], [])
    robot = built.system.slaves["robot"]
    distances = []
    try:
        ex.initialize()
        while len(distances) < max_steps and not (distances and distances[-1] < radius):
            ex.step()
            distances.append(robot.get(["distance"])[0])
    finally:
        ex.close()
    return distances


def planar_starts(count: int, seed: int) -> list[dict]:
    """Episode starts drawn as beacon_planar.yaml draws them (position, heading, beacon in the plane)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        x, y = rng.uniform(-1, 1, 2)
        bx, by = rng.uniform(-12, 12, 2)
        start = {
            "start_position[0]": x,
            "start_position[1]": y,
            "start_rotation[2]": rng.uniform(-3.1, 3.1),
            "beacon_position[0]": bx,
            "beacon_position[1]": by,
        }
        out.append({k: float(v) for k, v in start.items()})
    return out


@pytest.fixture(scope="module")
def trained(tmp_path_factory) -> Path:
    """The planar protocol learned with our master (seed 1, 12 000 steps of 0.2 s)."""
    out = tmp_path_factory.mktemp("planar")
    assert main(["run", str(PLANAR), "-o", str(out), "--steps", "12000", "--no-progress"]) == 0
    return out


def test_plant_and_learned_controller_fmus_fly_to_the_beacon_under_libcosim(trained, plant_fmu, tmp_path):
    """Exported plant + frozen controller (the knowledge of the run above) under libcosim, a fresh
    execution per fixed start: the closed loop is the one our master computes (Jacobi, as libcosim),
    and the learned controller reaches the beacon from at least half of the starts (measured 11 of
    16), three times as often as the same FMU with no knowledge (the bootstrap's random signals)."""
    learned = tmp_path / "AstroBabyController.fmu"
    assert main(["export", "controller", "--kb", str(trained / "kb.sqlite"), "--frozen", "-o", str(learned)]) == 0
    assert validate_fmu(str(learned)) == []
    blank_run = tmp_path / "blank"
    assert main(["run", str(PLANAR), "-o", str(blank_run), "--steps", "1", "--no-progress"]) == 0
    blank = tmp_path / "Blank.fmu"
    assert main(["export", "controller", "--kb", str(blank_run / "kb.sqlite"), "--frozen", "-o", str(blank)]) == 0
    starts = planar_starts(16, seed=7)
    theirs = libcosim_episode(plant_fmu, learned, starts[0], 0.2, 60, 1.0)
    ours = our_episode(plant_fmu, learned, starts[0], 0.2, 60, 1.0, "jacobi")
    np.testing.assert_allclose(theirs, ours, rtol=0, atol=1e-9)  # m, over 60 steps of 0.2 s
    rate = {
        name: np.mean([libcosim_episode(plant_fmu, fmu, s, 0.2, 400, 1.0)[-1] < 1.0 for s in starts])
        for name, fmu in (("learned", learned), ("blank", blank))
    }
    assert rate["learned"] >= max(0.5, 3 * rate["blank"]), rate


def test_a_still_learning_controller_fmu_goes_on_learning_in_its_run_dir(trained, tmp_path):
    out = tmp_path / "Learning.fmu"
    assert main(["export", "controller", "--kb", str(trained / "kb.sqlite"), "-o", str(out)]) == 0
    work = tmp_path / "work"
    c = fmu_slave("c", {"fmu": str(out), "start": {"run_dir": str(work)}})
    c.setup(0.0)
    rng = np.random.default_rng(3)
    try:
        for k in range(150):
            c.set(
                {"percept[0]": 8.0 + rng.normal(), "percept[1]": rng.normal(), "percept[2]": rng.normal(), "goal": 8.0}
            )
            c.step(k * 0.2, 0.2)
        assert c.get(["n_levels"])[0] >= 2  # it acts on the knowledge it was given
    finally:
        c.terminate()
    with sqlite3.connect(work / "kb.sqlite") as db, sqlite3.connect(trained / "kb.sqlite") as before:
        step = lambda d: int(dict(d.execute("SELECT key, value FROM meta"))["step"])  # noqa: E731
        assert step(db) == step(before) + 150


def test_a_knowledge_base_that_does_not_fit_the_learner_is_one_line(trained, tmp_path, capsys):
    out = str(tmp_path / "c.fmu")
    kb = str(trained / "kb.sqlite")
    one_line_error(
        capsys,
        ["export", "controller", "--kb", kb, "--param", "percept_size=4", "-o", out],
        "made for 3 percept and 2 action channels",
        "has 4 and 2",
    )
    one_line_error(
        capsys,
        ["export", "controller", "--kb", kb, "--param", "perception.bins=-1", "-o", out],
        "parameters.perception.bins",
        "greater than 0",
    )
    no_learner = str(ROOT / "scenarios" / "open_loop_slew.yaml")
    one_line_error(
        capsys,
        ["export", "controller", "--kb", kb, "--scenario", no_learner, "-o", out],
        "no single schema-learner component",
    )
    assert not Path(out).exists()


def test_under_libcosim_a_still_learning_controller_keeps_what_it_learned(trained, plant_fmu, tmp_path):
    """libcosim calls an FMU from several threads: the knowledge base must not mind."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimSlave import CosimLocalSlave

    out = tmp_path / "Learning.fmu"
    assert main(["export", "controller", "--kb", str(trained / "kb.sqlite"), "-o", str(out)]) == 0
    work = tmp_path / "work"
    vr = {v.name: v.valueReference for v in read_model_description(str(out)).modelVariables}
    ex = CosimExecution.from_step_size(step_size=round(0.2e9))
    c = ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(out), instance_name="learner"))
    assert ex.string_initial_value(slave_index=c, variable_reference=vr["run_dir"], value=str(work))
    assert ex.step(step_count=40)
    del ex  # libcosim terminates the FMU: the learner commits
    with sqlite3.connect(work / "kb.sqlite") as db, sqlite3.connect(trained / "kb.sqlite") as before:
        step = lambda d: int(dict(d.execute("SELECT key, value FROM meta"))["step"])  # noqa: E731
        assert step(db) == step(before) + 40


def test_the_frozen_controller_fmu_is_the_native_frozen_learner(trained, tmp_path):
    """Same code underneath: given the same percepts, the FMU's actions are the native frozen
    learner's (the run's parameters and knowledge), bit for bit; and it is a conformant slave."""
    from astrobaby.controller import schema_learner
    from astrobaby.controller.export import learner_parameters

    out = tmp_path / "Frozen.fmu"
    assert main(["export", "controller", "--kb", str(trained / "kb.sqlite"), "--frozen", "-o", str(out)]) == 0
    params, _ = learner_parameters(trained / "kb.sqlite", None, None, {})
    run_dir = tmp_path / "native"
    run_dir.mkdir()
    (run_dir / "kb.sqlite").write_bytes((trained / "kb.sqlite").read_bytes())
    native = schema_learner("learner", dict(params, frozen=True, run_dir=str(run_dir)))
    fmu = fmu_slave("learner", {"fmu": str(out)})
    rng = np.random.default_rng(5)
    percepts = [np.array([6.0 + 2 * rng.normal(), rng.uniform(-3, 3), rng.normal()]) for _ in range(120)]
    native.setup(0.0)
    fmu.setup(0.0)
    try:
        levels = set()
        for k, x in enumerate(percepts):
            native.set({"percept": x, "goal": x[0]})
            fmu.set({"percept[0]": x[0], "percept[1]": x[1], "percept[2]": x[2], "goal": x[0]})
            native.step(k * 0.2, 0.2)
            fmu.step(k * 0.2, 0.2)
            a, level = native.get(["action", "acting_level"])
            assert fmu.get(["action[0]", "action[1]", "acting_level"]) == [*a.tolist(), level], f"step {k}"
            levels.add(level)
        assert len(levels) > 1  # its rules acted, not only the bootstrap
    finally:
        native.terminate()
        fmu.terminate()
    inputs = {"percept[0]": 5.0, "percept[1]": 0.3, "percept[2]": -0.1, "goal": 5.0}
    check_slave(lambda: fmu_slave("c", {"fmu": str(out)}), inputs=inputs, dt=0.2)


# -- the learner, unchanged, against the exported plant FMU (issue 6, point 3) ---------------------


def fmu_scenario(plant_fmu: Path, out: Path, random: bool = False) -> Path:
    """scenarios/plant_fmu.yaml pointing at ``plant_fmu``; ``random``: the bootstrap alone (the
    learner never calibrates, so it never generalizes and every move is a random signal)."""
    spec = yaml.safe_load((ROOT / "scenarios" / "plant_fmu.yaml").read_text())
    spec["components"]["plant"]["parameters"]["fmu"] = str(plant_fmu)
    if random:
        spec["components"]["learner"]["parameters"].setdefault("perception", {})["calibration_steps"] = 10**9
    path = out / ("plant_fmu_random.yaml" if random else "plant_fmu.yaml")
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def test_in_the_plane_the_learner_reaches_the_beacon_of_the_exported_plant_in_most_episodes(plant_fmu, tmp_path):
    """plant_fmu.yaml, the planar protocol against the pythonfmu plant FMU through fmpy: over the last
    two thirds of the episodes the learner reaches the beacon in at least half of them, three times
    as often as a random policy (one seed; 24 000 of the scenario's 30 000 steps, 12 000 for the
    random policy)."""
    from test_learner import assert_reaches_the_beacon

    assert (
        main(
            [
                "run",
                str(fmu_scenario(plant_fmu, tmp_path)),
                "-o",
                str(tmp_path / "learned"),
                "--no-progress",
                "--steps",
                "24000",
            ]
        )
        == 0
    )
    assert (
        main(
            [
                "run",
                str(fmu_scenario(plant_fmu, tmp_path, random=True)),
                "-o",
                str(tmp_path / "random"),
                "--no-progress",
                "--steps",
                "12000",
            ]
        )
        == 0
    )
    assert_reaches_the_beacon(tmp_path / "learned", tmp_path / "random")


_GLIBC_HEAP = re.compile(r"corrupted double-linked list|double free or corruption|free\(\): invalid")


def test_the_plant_fmu_runs_through_fmpy_in_20_fresh_processes_without_a_crash(plant_fmu, tmp_path):
    """``fmpy simulate`` on the exported plant once ended with ``corrupted double-linked list`` (SIGABRT)
    after writing its CSV, 1 run of 16 (docs/reliability.md): 20 fresh processes, two at a time, each
    exits 0 with nothing on stderr and its CSV whole (a header and the DefaultExperiment's rows) -- or
    with glibc's heap abort of pythonfmu 0.7.0's exit (its CSV whole all the same), in fewer than half of
    them: that defect's rate depends on the machine's load (3 of 20 once in the suite, 0 of 200 alone the
    same hour), so the test bounds it as rare, not at a count; any other failure fails it."""
    import subprocess
    import sys
    from concurrent.futures import ThreadPoolExecutor

    def simulate(k: int) -> tuple[int, str, int]:
        out = tmp_path / f"run{k}.csv"
        cmd = [
            sys.executable,
            "-c",
            "from fmpy.cli import main; main()",
            "simulate",
            str(plant_fmu),
            "--output-file",
            str(out),
        ]
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
        rows = out.read_text().splitlines() if out.is_file() else []
        return proc.returncode, proc.stderr, len(rows)

    with ThreadPoolExecutor(2) as pool:
        results = list(pool.map(simulate, range(20)))
    # pythonfmu 0.7.0's own defect at process exit, after the work (docs/reliability.md): glibc's abort,
    # with the CSV whole -- the one failure that is not ours; any other fails the test
    theirs = [r for r in results if r[0] in (-6, 134) and _GLIBC_HEAP.search(r[1])]
    ours = [r for r in results if r not in theirs]
    assert [(code, err) for code, err, _ in ours] == [(0, "")] * len(ours), ours
    assert len(theirs) < len(results) / 2, theirs  # rare, not systematic (docs/reliability.md)
    assert len({n for _, _, n in results}) == 1 and results[0][2] > 2  # every CSV whole, theirs too
