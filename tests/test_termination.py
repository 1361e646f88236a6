"""FMI termination is a normal end (issue 16, point 6): a slave that asks to end the simulation -- a
co-simulation FMU's ``fmi2Discard`` + ``fmi2Terminated``, FMI 3 ``terminateSimulation``; a model-exchange
FMU's ``terminateSimulation`` from ``fmi2CompletedIntegratorStep`` or ``fmi2NewDiscreteStates`` -- stops the
run at that time, with its results, status ``terminated`` and exit 0; ``astrobaby simulate`` then gives
what fmpy gives."""

import csv
import json
import textwrap

import fmpy
import numpy as np
import pytest
from slaves import Integrator, IntegratorParams

from astrobaby.cosim.algorithm import FixedStepAlgorithm, Options
from astrobaby.cosim.cli import main
from astrobaby.cosim.execution import Execution
from astrobaby.cosim.slave import StepStatus
from astrobaby.cosim.system import System
from astrobaby.cosim.variables import parse_connection, parse_ref

STEPS = 10  # the terminate variant asks after 10 steps (tests/fmus/build.py TERMINATE_AFTER)


def table(path) -> dict[str, np.ndarray]:
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


class Stopper(Integrator):
    """An integrator that asks to end the simulation once it reaches ``stop_at`` (s)."""

    def __init__(self, name, stop_at):
        super().__init__(name, IntegratorParams())
        self.stop_at = stop_at

    def step(self, t, dt):
        super().step(t, dt)
        return StepStatus.TERMINATE if self.t >= self.stop_at - 1e-9 else StepStatus.OK


@pytest.mark.parametrize("kind", ["gauss-seidel", "jacobi"])
def test_a_slave_that_asks_to_end_ends_the_execution_after_its_step(kind):
    """Its step counts: its outputs are read, the slaves after it step too, observers see the step."""
    s = System()
    s.add_slave(Stopper("stop", stop_at=0.3))
    s.add_slave(Integrator("late", IntegratorParams()))
    s.connect(*parse_connection("late.u <- stop.x"))
    alg = FixedStepAlgorithm(s, kind, read=[parse_ref("late.x")])
    ex = Execution(alg, 0.1)
    assert ex.run(10) == 3
    assert ex.terminated == ("stop", pytest.approx(0.3))
    assert s.slaves["late"].t == pytest.approx(0.3) and alg.value(parse_ref("stop.x")) == 0.0


def test_a_slave_that_asks_to_end_in_a_halved_step_takes_no_second_half():
    """With step rejection, a slave asking to end in the first half of a retried step ends the run there."""
    from slaves import euler

    s = System()
    s.add_slave(euler("e", {"h_max": 0.05}))  # discards steps of 0.1: halves
    s.add_slave(Stopper("stop", stop_at=0.05))
    alg = FixedStepAlgorithm(s, read=[parse_ref("e.x")], options=Options(min_step=0.01))
    ex = Execution(alg, 0.1)
    assert ex.run(10) == 1
    assert ex.terminated == ("stop", pytest.approx(0.05)) and s.slaves["stop"].t == pytest.approx(0.05)


@pytest.mark.parametrize("fmi", [2, 3])
def test_simulate_stops_where_the_fmu_asks_and_matches_fmpy(build_fmu, tmp_path, capsys, fmi):
    path = build_fmu("ode", fmi, "terminate")
    out = tmp_path / "ours.csv"
    assert main(["simulate", str(path), "-o", str(out), "--no-progress"]) == 0
    assert capsys.readouterr().out.strip().splitlines()[-1] == (
        f"{STEPS} steps of 0.1 s to t=1 s (the FMU asked to terminate at t=1 s) -> {out}"
    )
    ours, theirs = table(out), fmpy.simulate_fmu(str(path))  # DefaultExperiment: to 3 s at 0.1 s
    assert list(ours) == list(theirs.dtype.names) == ["time", "x", "y"]
    assert len(ours["time"]) == len(theirs) == STEPS + 1
    for name in ours:
        np.testing.assert_allclose(ours[name], theirs[name], rtol=1e-12, atol=1e-15, err_msg=name)


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("variant", ["me_terminate_step", "me_terminate_event"])
def test_simulate_stops_where_a_model_exchange_fmu_asks_and_matches_fmpy(build_fmu, tmp_path, capsys, variant, fmi):
    """At t = 1 s the FMU asks to end from its completed integrator step, or at a time event there.  fmpy
    records no row at the time a completed integrator step asks (it leaves its loop before it samples);
    at a time event it has sampled that time already.  Every row fmpy has, ours has too (CVode on both
    sides, relative tolerance 1e-10: 100x that), and ours is the exact x = e^{-t} to the last."""
    path = build_fmu("ode", fmi, variant)
    out = tmp_path / "ours.csv"
    assert main(["simulate", str(path), "-o", str(out), "--no-progress"]) == 0
    assert capsys.readouterr().out.strip().splitlines()[-1] == (
        f"{STEPS} steps of 0.1 s to t=1 s (the FMU asked to terminate at t=1 s) -> {out}"
    )
    ours, theirs = table(out), fmpy.simulate_fmu(str(path), output_interval=0.1)
    assert list(ours) == list(theirs.dtype.names) == ["time", "x", "y"]
    n = STEPS if variant == "me_terminate_step" else STEPS + 1
    assert len(ours["time"]) == STEPS + 1 and len(theirs) == n
    for name in ours:
        np.testing.assert_allclose(ours[name][:n], theirs[name], rtol=0, atol=1e-8, err_msg=name)
    np.testing.assert_allclose(ours["x"], np.exp(-ours["time"]), rtol=0, atol=1e-8)


@pytest.mark.parametrize(
    "fmi,variant",
    [(2, "terminate"), (3, "terminate")]
    + [(f, v) for f in (2, 3) for v in ("me_terminate_step", "me_terminate_event")],
)
def test_a_run_an_fmu_ends_is_terminated_not_failed(build_fmu, tmp_path, capsys, fmi, variant):
    """Next to another component: the run stops at that time, results written, exit 0, status terminated."""
    scenario = tmp_path / "s.yaml"
    scenario.write_text(
        textwrap.dedent(
            f"""\
            name: ends
            step: 0.1
            stop: {{steps: 30}}
            components:
              src: {{type: schedule, parameters: {{time: [0], signals: {{u: [0.5]}}}}}}
              m: {{type: fmu, parameters: {{fmu: {build_fmu("ode", fmi, variant)}}}}}
              sum: {{type: test-integrator}}
            connections: [m.u <- src.u, sum.u <- m.y]
            """
        )
    )
    out = tmp_path / "out"
    assert main(["run", str(scenario), "-o", str(out), "--no-progress"]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    assert (
        captured.out.strip()
        .splitlines()[-1]
        .endswith(f"(terminated: m asked to end the simulation at t=1 s) -> {out}/")
    )
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "terminated" and "error" not in summary
    assert summary["terminated"] == {"component": "m", "time": pytest.approx(1.0)}
    assert summary["steps"] == STEPS and summary["end_time"] == pytest.approx(1.0)
    signals = table(out / "signals.csv")
    np.testing.assert_allclose(signals["time"], np.arange(STEPS + 1) * 0.1, atol=1e-12)
    assert signals["sum.x"][-1] > 0  # the integrator after the FMU stepped in the last step too


def test_an_fmu_step_after_termination_is_not_taken(build_fmu):
    """The master stops stepping: the FMU would call a further doStep an error."""
    from astrobaby.cosim.fmu import fmu as make_fmu

    slave = make_fmu("m", {"fmu": str(build_fmu("ode", 2, "terminate"))})
    slave.setup(0.0)
    try:
        statuses = [slave.step(0.1 * k, 0.1) for k in range(STEPS)]
        assert statuses == [StepStatus.OK] * (STEPS - 1) + [StepStatus.TERMINATE]
        assert slave.get(["x"]) == [pytest.approx(np.exp(-1.0))]  # outputs at the end of the last step
    finally:
        slave.terminate()
