"""scenarios/oscillator.yaml: the learner, unchanged, against a plant made elsewhere --
crane-fmu's HarmonicOscillator6D.fmu (FMI 2.0, PythonFMU) -- driving x[0] to a setpoint with
f[0]; and what the scenario needs of the master: an FMU located in an installed package, start
values of outputs drawn at every episode reset, a reach criterion on a setpoint error held."""

import json

import numpy as np
import pytest
from policies import random_policy
from test_learner import ROOT, reach_rate
from test_third_party_fmu import damped

from astrobaby.cosim.cli import main
from astrobaby.cosim.fmu import FmuParams, open_slave
from astrobaby.cosim.testing import check_slave

SCENARIO = ROOT / "scenarios" / "oscillator.yaml"
OSCILLATOR = {"package": "crane-fmu", "path": "examples/HarmonicOscillator6D.fmu"}


def unit(k: int, x: float) -> np.ndarray:
    v = np.zeros(6)
    v[k] = x
    return v


def test_the_fmu_found_in_its_package_is_a_slave():
    check_slave(lambda: open_slave("osc", FmuParams(fmu=OSCILLATOR)), inputs={"f": unit(0, 0.5)}, dt=0.1)


def test_start_values_of_its_outputs_take_effect_at_the_next_reset():
    """x and v are outputs with initial="exact": declared resettable; a value set for them is kept
    for the next initialization (fmi2Reset) instead of being written into the running FMU."""
    slave = open_slave("osc", FmuParams(fmu=OSCILLATOR))
    shapes = {v.name: (v.causality, v.resettable) for v in slave.variables()}
    assert shapes["x"] == ("output", True) and shapes["v"] == ("output", True)
    assert shapes["f"] == ("input", False)
    try:
        slave.setup(0.0)
        slave.set({"f": unit(0, 1.0)})
        for n in range(20):
            slave.step(n * 0.1, 0.1)
        moved = slave.get(["x"])[0][0]
        slave.set({"x": unit(0, 0.7)})
        assert slave.get(["x"])[0][0] == moved  # not written into the running FMU
        slave.reset(2.0)
        assert slave.get(["x", "v"])[0][0] == 0.7
        xs = []
        for n in range(50):  # released, no force: it rings down
            slave.step(2.0 + n * 0.1, 0.1)
            xs.append(slave.get(["x"])[0][0])
    finally:
        slave.terminate()
    assert moved == pytest.approx(damped(2.0, force=1.0), abs=1e-6)
    assert max(abs(x - damped((n + 1) * 0.1, x0=0.7)) for n, x in enumerate(xs)) < 1e-6


def one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert err.startswith("astrobaby: error: ") and "\n" not in err and "Traceback" not in err, err
    return err


@pytest.mark.parametrize(
    "old, new, message",
    [
        (
            "{package: crane-fmu,",
            "{package: no-such-package-here,",
            "components.plant.parameters.fmu: no installed package 'no-such-package-here' "
            "(pip install no-such-package-here)",
        ),
        (
            "examples/HarmonicOscillator6D.fmu",
            "examples/Oscillator.fmu",
            "package 'crane-fmu' has no file 'examples/Oscillator.fmu'; its FMUs: examples/DrivingForce.fmu, "
            "examples/HarmonicOscillator6D.fmu",
        ),
        (
            "path: examples/HarmonicOscillator6D.fmu}",
            "file: examples/HarmonicOscillator6D.fmu}",
            "give a path, or {package: NAME, path: FILE}",
        ),
        ("    x: {low: [-1.5, 0, 0, 0, 0, 0]", "    x: {low: [-1.5, 0, 0]", "does not match plant.x of shape (6,)"),
    ],
)
def test_bad_input_in_the_scenario_is_one_line(tmp_path, capsys, old, new, message):
    text = SCENARIO.read_text()
    assert old in text
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace(old, new, 1))
    assert main(["validate", str(path)]) == 2
    err = one_line_error(capsys)
    assert message in err and "bad.yaml:" in err, err


def test_the_learner_drives_x0_to_the_setpoint_far_more_often_than_random(tmp_path):
    """The setpoint 1.0 held within 0.1 for 2 s: reached in at least half of the last two thirds
    of the episodes, and at least 3 times as often as by a random policy (the bootstrap alone:
    calibration never ends) on the same scenario.  One seed, 2000 of the scenario's 6000 steps
    (about 20 episodes) and 1200 for the random policy: each episode reset re-creates the FMU's
    Python model, which takes about 1 s."""
    learned, random = tmp_path / "learned", tmp_path / "random"
    assert main(["run", str(SCENARIO), "-o", str(learned), "--no-progress", "--steps", "2000"]) == 0
    events = json.loads((learned / "summary.json").read_text())["components"]["learner"]["events"]
    assert [e["kind"] for e in events].count("goal judged ahead") == 1  # x[0] passed its setpoint
    random_scenario = tmp_path / "random.yaml"
    random_scenario.write_text(random_policy(SCENARIO.read_text()))
    assert main(["run", str(random_scenario), "-o", str(random), "--no-progress", "--steps", "1200"]) == 0
    rate, random_rate = reach_rate(learned), reach_rate(random)
    assert rate >= max(0.5, 3 * random_rate), (rate, random_rate)
