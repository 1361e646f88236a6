"""Model-exchange FMUs (cosim.fmu.me): CVode against the analytic solution and against the CS FMU.

The ``ode`` model is x' = -a x + b u (a = b = x0 = 1).  Its ME-only variant
has DefaultExperiment tolerance 1e-10; CVode's global relative error over
0..3 s is about 20x its relative tolerance (abs. tolerance = nominal 1 x rtol),
so the bounds below are 100x the tolerance used.
"""

import csv
import math
import re
import textwrap
import zipfile

import pytest

from astrobaby.cosim.cli import main
from astrobaby.cosim.errors import FmuError
from astrobaby.cosim.fmu import FmuSlave, MeFmuSlave
from astrobaby.cosim.fmu import fmu as make_fmu
from astrobaby.cosim.slave import StepStatus
from astrobaby.cosim.testing import check_slave


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def scenario(tmp_path, text, name="s.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


@pytest.fixture(scope="session")
def me_fmu(build_fmu):
    return build_fmu("ode", 2, "model_exchange_only")


@pytest.fixture(scope="session")
def both_fmu(me_fmu, tmp_path_factory):
    """The ME-only ode FMU with a <CoSimulation> element added (its binary has both APIs).

    The builder has no variant with both interfaces; this is the same binary and XML
    plus one element, so the two interfaces run the same model.
    """
    out = tmp_path_factory.mktemp("both") / "ode_both-fmi2.fmu"
    with zipfile.ZipFile(me_fmu) as src, zipfile.ZipFile(out, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                xml = data.decode("utf-8")
                me = re.search(r"<ModelExchange([^>]*)/>", xml)
                cs = f'<CoSimulation{me.group(1)} canHandleVariableCommunicationStepSize="true"/>'
                data = xml.replace(me.group(0), me.group(0) + "\n  " + cs).encode("utf-8")
            dst.writestr(item, data)
    return out


def run_steps(slave, n, dt, u=0.0, t0=0.0):
    xs = []
    for k in range(n):
        slave.set({"u": u})
        assert slave.step(t0 + k * dt, dt) is StepStatus.OK
        xs.append(slave.get(["x"])[0])
    return xs


def test_simulate_an_me_only_fmu_matches_the_analytic_solution(me_fmu, tmp_path):
    out = tmp_path / "out.csv"
    assert main(["simulate", str(me_fmu), "-o", str(out), "--no-progress", "--start", "a=2.0", "x0=3"]) == 0
    r = rows(out)
    assert list(r[0]) == ["time", "x", "y"]
    assert float(r[-1]["time"]) == pytest.approx(3.0) and len(r) == 31
    for row in r:  # DefaultExperiment tolerance 1e-10
        t = float(row["time"])
        assert float(row["x"]) == pytest.approx(3.0 * math.exp(-2.0 * t), rel=1e-7)


@pytest.mark.parametrize("tolerance", [1e-4, 1e-6, 1e-8])
def test_the_tolerance_parameter_sets_cvode_relative_tolerance(me_fmu, tolerance):
    s = make_fmu("m", {"fmu": str(me_fmu), "tolerance": tolerance})
    assert isinstance(s, MeFmuSlave) and s.rtol == tolerance
    s.setup(0.0)
    try:
        xs = run_steps(s, 30, 0.1)
    finally:
        s.terminate()
    errors = [abs(x / math.exp(-0.1 * (k + 1)) - 1) for k, x in enumerate(xs)]
    assert max(errors) < 100 * tolerance


def test_an_input_csv_drives_the_me_fmu(me_fmu, tmp_path):
    inp = tmp_path / "in.csv"
    inp.write_text("time,u\n0,1.0\n3,1.0\n")
    out = tmp_path / "out.csv"
    assert (
        main(
            [
                "simulate",
                str(me_fmu),
                "--input",
                str(inp),
                "-o",
                str(out),
                "--no-progress",
                "--start",
                "x0=0.25",
                "--stop-time",
                "2",
                "--step-size",
                "0.5",
            ]
        )
        == 0
    )
    r = rows(out)
    assert float(r[-1]["time"]) == 2.0
    for row in r:  # x' = -x + 1
        t = float(row["time"])
        assert float(row["x"]) == pytest.approx(1 - (1 - 0.25) * math.exp(-t), rel=1e-7)


def test_an_fmu_with_both_interfaces_uses_cs_unless_me_is_asked_for(both_fmu, tmp_path):
    cs = make_fmu("m", {"fmu": str(both_fmu)})
    me = make_fmu("m", {"fmu": str(both_fmu), "interface": "me", "tolerance": 1e-8})
    assert type(cs) is FmuSlave and type(me) is MeFmuSlave
    results = []
    for s in (cs, me):
        s.setup(0.0)
        try:
            results.append(run_steps(s, 20, 0.05, u=1.0))
        finally:
            s.terminate()
    assert results[1] == pytest.approx(results[0], rel=1e-6)
    assert results[0][-1] == pytest.approx(1.0, rel=1e-12)  # x0 = 1, u = 1: at rest
    # in a scenario
    text = f"""\
        name: forced
        step: 0.1
        stop: {{time: 1.0}}
        components:
          m: {{type: fmu, parameters: {{fmu: {both_fmu}, interface: me, start: {{x0: 2.0}}}}}}
        record: [m.x]
        """
    assert main(["run", str(scenario(tmp_path, text)), "-o", str(tmp_path / "o"), "--no-progress"]) == 0
    assert float(rows(tmp_path / "o" / "signals.csv")[-1]["m.x"]) == pytest.approx(2 * math.exp(-1), rel=1e-7)


def test_asking_for_an_interface_the_fmu_lacks_names_the_fmu(build_fmu, me_fmu, tmp_path, capsys):
    with pytest.raises(FmuError, match=r"FMU .*ode-fmi2\.fmu: unsupported FMU kind: it offers co-simulation"):
        make_fmu("m", {"fmu": str(build_fmu("ode", 2)), "interface": "me"})
    with pytest.raises(FmuError, match="it offers model exchange"):
        make_fmu("m", {"fmu": str(me_fmu), "interface": "cs"})
    text = f"""\
        name: bad
        step: 0.1
        stop: {{steps: 1}}
        components:
          m: {{type: fmu, parameters: {{fmu: {me_fmu}, interface: xx}}}}
        """
    assert main(["run", str(scenario(tmp_path, text)), "-o", str(tmp_path / "o"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "components.m.parameters.interface" in err and err.count("\n") == 1


def test_me_fmu_is_a_slave(me_fmu):
    check_slave(lambda: make_fmu("m", {"fmu": str(me_fmu)}), inputs={"u": 0.5})


def test_a_parameter_set_mid_run_goes_through_event_mode(me_fmu):
    s = make_fmu("m", {"fmu": str(me_fmu), "tolerance": 1e-10})
    s.setup(0.0)
    try:
        x1 = run_steps(s, 10, 0.1)[-1]
        s.set({"a": 2.0})
        x2 = run_steps(s, 10, 0.1, t0=1.0)[-1]
        assert x1 == pytest.approx(math.exp(-1.0), rel=1e-7)
        assert x2 == pytest.approx(math.exp(-1.0) * math.exp(-2.0), rel=1e-7)
        s.reset(0.0)  # parameters set since take effect
        assert run_steps(s, 10, 0.1)[-1] == pytest.approx(math.exp(-2.0), rel=1e-7)
    finally:
        s.terminate()


def test_rollback_with_the_fmu_state_is_exact(me_fmu):
    s = make_fmu("m", {"fmu": str(me_fmu)})
    s.setup(0.0)
    try:
        assert s.can_get_state
        run_steps(s, 3, 0.1, u=1.0)
        state = s.get_state()
        ahead = run_steps(s, 5, 0.1, u=-1.0, t0=0.3)
        s.set_state(state)
        assert run_steps(s, 5, 0.1, u=-1.0, t0=0.3) == ahead
    finally:
        s.terminate()


def test_terminate_without_setup_and_twice_after_setup(me_fmu):
    make_fmu("m", {"fmu": str(me_fmu)}).terminate()
    s = make_fmu("m", {"fmu": str(me_fmu)})
    s.setup(0.0)
    s.terminate()
    s.terminate()


def test_an_me_fmu_in_a_scenario_equals_the_cs_fmu(build_fmu, me_fmu, tmp_path):
    # src (linear ramp, held over each step by the master) -> plant -> follower (CS).
    # The CS ode uses the exact solution for a held input, so CS and ME plants agree to CVode's tolerance.
    def text(plant, extra=""):
        return f"""\
            name: chain
            step: 0.05
            stop: {{time: 2.0}}
            components:
              src: {{type: schedule, parameters: {{interpolation: linear, time: [0, 2], signals: {{u: [0.0, 2.0]}}}}}}
              plant: {{type: fmu, parameters: {{fmu: {plant}{extra}}}}}
              follower: {{type: fmu, parameters: {{fmu: {build_fmu("ode", 3)}, start: {{x0: 0.0}}}}}}
            connections: [plant.u <- src.u, follower.u <- plant.y]
            record: [plant.x, follower.x]
            """

    me = scenario(tmp_path, text(me_fmu, ", tolerance: 1e-10"), "me.yaml")
    cs = scenario(tmp_path, text(build_fmu("ode", 2)), "cs.yaml")
    assert main(["run", str(me), "-o", str(tmp_path / "me"), "--no-progress"]) == 0
    assert main(["run", str(cs), "-o", str(tmp_path / "cs"), "--no-progress"]) == 0
    rm, rc = rows(tmp_path / "me" / "signals.csv"), rows(tmp_path / "cs" / "signals.csv")
    assert len(rm) == len(rc) == 41
    for a, b in zip(rm, rc):
        assert a["time"] == b["time"]
        for k in ("plant.x", "follower.x"):
            assert float(a[k]) == pytest.approx(float(b[k]), rel=1e-7, abs=1e-9), (a["time"], k)


class SawModel:
    """A stand-in for fmpy's FMU2Model: x' = -1 from x = 1; the state event x = 0 resets x to 1;
    a time event at ``t_event`` is logged (or asks to terminate).  The project's FMUs have neither."""

    def __init__(self, t_event=0.55, terminate=False):
        self.t, self.x, self.t_event, self.terminate, self.events = 0.0, 1.0, t_event, terminate, []

    def setTime(self, t):
        self.t = t

    def getContinuousStates(self, px, nx):
        px[0] = self.x

    def setContinuousStates(self, px, nx):
        self.x = px[0]

    def getDerivatives(self, px, nx):
        px[0] = -1.0

    def getEventIndicators(self, pz, nz):
        pz[0] = self.x

    def getNominalsOfContinuousStates(self, px, nx):
        px[0] = 1.0

    def completedIntegratorStep(self, no_set_fmu_state_prior=True):
        return False, False

    def enterEventMode(self):
        pass

    def enterContinuousTimeMode(self):
        pass

    def newDiscreteStates(self):
        if abs(self.x) < 1e-6:
            self.x = 1.0
            self.events.append(("state", self.t))
        elif abs(self.t - self.t_event) < 1e-9:
            self.events.append(("time", self.t))
        pending = self.t < self.t_event - 1e-9
        return False, self.terminate and not pending, False, True, pending, self.t_event


def with_model(me_fmu, model):
    """An ME slave whose FMU calls go to ``model`` (the real instance is kept for terminate)."""
    s = make_fmu("saw", {"fmu": str(me_fmu), "tolerance": 1e-10})
    s.setup(0.0)
    real, s._fmu = s._fmu, model
    s.opened.md.numberOfEventIndicators = 1
    s._solver = s._new_solver(0.0)
    s._update_discrete(0.0)
    return s, real


def test_time_and_state_events_inside_steps(me_fmu):
    model = SawModel()
    s, real = with_model(me_fmu, model)
    try:
        xs = []
        for k in range(17):  # 0.15 s steps to 2.55 s: every event inside a step
            assert s.step(k * 0.15, 0.15) is StepStatus.OK
            xs.append(model.x)
    finally:
        s._fmu, s._solver = real, None
        s.terminate()
    kinds = [e[0] for e in model.events]
    assert kinds == ["time", "state", "state"]
    assert model.events[0][1] == pytest.approx(0.55, abs=1e-12)  # integrated to the time event exactly
    assert [t for _, t in model.events[1:]] == pytest.approx([1.0, 2.0], abs=1e-7)  # roots found by CVode
    for k, x in enumerate(xs):
        t = (k + 1) * 0.15
        assert x == pytest.approx(1 - (t - math.floor(t)), abs=1e-6), t


def test_the_fmu_asking_to_terminate_at_an_event_inside_a_step_ends_there(me_fmu):
    """A time event at 0.25 s, inside the third step, where the FMU asks to end: that step returns
    TERMINATE with the FMU left at 0.25 s (not integrated on to 0.3 s), and no step follows."""
    model = SawModel(t_event=0.25, terminate=True)
    s, real = with_model(me_fmu, model)
    try:
        assert [s.step(k * 0.1, 0.1) for k in range(3)] == [StepStatus.OK] * 2 + [StepStatus.TERMINATE]
        assert model.t == pytest.approx(0.25, abs=1e-12) and model.x == pytest.approx(0.75, abs=1e-6)
        with pytest.raises(
            FmuError, match=r"FMU .*model_exchange_only.*: the FMU asked to terminate at t=0\.25; no more"
        ):
            s.step(0.3, 0.1)
    finally:
        s._fmu, s._solver = real, None
        s.terminate()
