"""FMUs out of process (``isolate: true``): a crash or a hang of the FMU ends the run with one line,
exit 2, status ``error``, files and knowledge base intact, no process left behind; a signal stops a run
whose isolated FMU hangs; isolated and in-process runs give the same results."""

from __future__ import annotations

import csv
import json
import mmap
import os
import select
import signal
import sqlite3
import struct
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import psutil
import pytest

from astrobaby.cosim.cli import main
from astrobaby.cosim.fmu import fmu, protocol
from astrobaby.cosim.fmu.child import _Child
from astrobaby.cosim.fmu.protocol import STAGE_SIZE, Codec, Op, frame, spec_of, spin
from astrobaby.cosim.slave import StepStatus
from astrobaby.cosim.testing import check_slave

ROOT = Path(__file__).resolve().parents[1]
CRASH_AFTER = 3  # tests/fmus/build.py: the crash variants' doStep after 3 completed steps
MULTIPLE = 40  # the FMU steps every 40th base step: it crashes in base step 120, after 4 episodes
BASE_STEP = 0.2
CRASH_STEP = CRASH_AFTER * MULTIPLE  # base steps completed before the one the FMU crashes in
CRASH_TIME = CRASH_STEP * BASE_STEP


def scenario(
    tmp_path: Path, path: Path, *, isolate: bool = True, timeout: float | None = None, multiple: int = MULTIPLE
) -> Path:
    """The planar robot and the learner (episodes of at most 30 steps) next to the FMU at ``path``,
    fed by the robot's distance and stepping every ``multiple`` steps; 400 steps of 0.2 s."""
    options = ", isolate: true" if isolate else ""
    options += f", step_timeout: {timeout}" if timeout is not None else ""
    text = textwrap.dedent(
        f"""\
        name: isolation
        seed: 1
        step: {BASE_STEP}
        stop: {{steps: 400}}
        order: [learner, robot, m]
        components:
          robot:
            type: exudyn-robot
            parameters:
              mass: 10.0
              inertia: [1.0, 2.0, 2.0]
              layout: custom
              channels:
                - {{name: main, range: [0, 1], nozzles: [{{position: [-0.5, 0, 0], direction: [1, 0, 0], max: 4.0}}]}}
                - name: yaw
                  range: [-1, 1]
                  nozzles:
                    - {{position: [0.5, 0, 0], direction: [0, 1, 0], max: 0.4}}
                    - {{position: [-0.5, 0, 0], direction: [0, -1, 0], max: 0.4}}
              substeps: 2
              sensors: {{off_axis: false}}
          learner: {{type: schema-learner, parameters: {{percept_size: 3, action_size: 2}}}}
          m: {{type: fmu, step_multiple: {multiple}, parameters: {{fmu: '{path}'{options}}}}}
        connections:
          - learner.percept <- robot.sensors
          - learner.goal <- robot.sensors[0]
          - robot.thrust <- learner.action
          - m.u <- robot.sensors[0]
        record: [robot.distance, robot.thrust, m.x, m.y]
        episodes:
          component: robot
          notify: [learner]
          reset:
            start_position: {{low: [-1, -1, 0], high: [1, 1, 0]}}
            start_rotation: {{low: [0, 0, -3.1], high: [0, 0, 3.1]}}
            beacon_position: {{low: [-12, -12, 0], high: [12, 12, 0]}}
          reach: {{signal: robot.distance, radius: 1.0}}
          max_steps: 30
        """
    )
    out = tmp_path / ("isolated.yaml" if isolate else "in_process.yaml")
    out.write_text(text)
    return out


def children() -> list[psutil.Process]:
    """This process's descendants still there (a zombie counts: it was not reaped).

    Python's own ``multiprocessing`` resource tracker is not counted: one is started for the test process by the
    first ``multiprocessing`` start in it (a sweep test's Dask cluster, run by the same pytest-xdist worker) and
    lives, by design, until the test process exits. No isolated FMU's process is started through it.
    """
    return [p for p in psutil.Process().children(recursive=True) if not _resource_tracker(p)]


def _resource_tracker(process: psutil.Process) -> bool:
    try:
        return "multiprocessing.resource_tracker" in " ".join(process.cmdline())
    except psutil.Error:  # gone, or a zombie whose command line cannot be read: count it
        return False


def rows(path: Path) -> list[dict[str, str]]:
    text = path.read_text()
    assert text.endswith("\n")  # whole rows only
    return list(csv.DictReader(text.splitlines()))


def kb_step(out: Path) -> int:
    kb = sqlite3.connect(f"file:{out / 'kb.sqlite'}?mode=ro", uri=True)
    try:
        assert kb.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
        return int(kb.execute("SELECT value FROM meta WHERE key = 'step'").fetchone()[0])
    finally:
        kb.close()


def assert_sound(out: Path, summary: dict) -> None:
    """The files a run stopped in step ``CRASH_STEP + 1`` leaves: whole, with their headers, the KB committed."""
    signals = rows(out / "signals.csv")
    assert list(signals[0])[:3] == ["time", "robot.distance", "robot.thrust[0]"] and "m.x" in signals[0]
    assert len(signals) == summary["steps"] + 1 == CRASH_STEP + 1  # after setup and after each complete step
    episodes = rows(out / "episodes.csv")
    assert list(episodes[0])[:3] == ["episode", "start_step", "steps"]
    assert len(episodes) == summary["episodes"] >= 3
    assert [int(r["episode"]) for r in episodes] == list(range(len(episodes)))
    # the learner stepped in the failed step before the FMU did; terminated (committed) after it
    assert kb_step(out) in (CRASH_STEP, CRASH_STEP + 1)


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize(
    ("variant", "how"), [("segfault", "died of SIGSEGV"), ("abort", "died of SIGABRT"), ("exit", "exited with code 3")]
)
def test_a_crashing_isolated_fmu_ends_the_run_in_one_line(build_fmu, tmp_path, capfd, variant, how, fmi):
    path = build_fmu("ode", fmi, variant)
    out = tmp_path / "run"
    assert main(["run", str(scenario(tmp_path, path)), "-o", str(out), "--no-progress"]) == 2
    err = capfd.readouterr().err  # the file descriptor: the child's own output would show too
    assert err.count("\n") == 1, err
    assert err.startswith("astrobaby: error: step at t=24 with dt=0.2 failed: m: ")
    assert err.endswith(f"the process of isolated component m {how} in fmi{fmi}DoStep at t={CRASH_TIME:g}\n")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "error" and "isolated component m " in summary["error"]
    assert_sound(out, summary)
    assert children() == []


@pytest.mark.parametrize("fmi", [2, 3])
def test_a_hung_isolated_fmu_is_killed_after_its_step_timeout(build_fmu, tmp_path, capfd, fmi):
    out = tmp_path / "run"
    start = time.monotonic()
    code = main(["run", str(scenario(tmp_path, build_fmu("ode", fmi, "hang"), timeout=0.5)), "-o", str(out)])
    assert code == 2 and time.monotonic() - start < 30
    err = capfd.readouterr().err.splitlines()[-1]  # the progress bar writes to stderr before it
    assert err.endswith(
        f"m: FMU {build_fmu('ode', fmi, 'hang')}: fmi{fmi}DoStep of isolated component m at t={CRASH_TIME:g} did "
        "not return within step_timeout 0.5 s; its process was killed"
    ), err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "error" and "step_timeout 0.5 s" in summary["error"]
    assert_sound(out, summary)
    assert children() == []


def fmu_process(run: psutil.Process, timeout: float = 60.0) -> psutil.Process:
    """The FMU's child process of ``run``, once it is inside its endless sleep (``clock_nanosleep``)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        assert run.is_running() and run.status() != psutil.STATUS_ZOMBIE, "the run ended before the hang"
        for child in run.children():
            try:
                if Path(f"/proc/{child.pid}/syscall").read_text().split()[0] in ("35", "230"):  # nanosleep
                    return child
            except (OSError, IndexError):
                pass
        time.sleep(0.05)
    raise AssertionError(f"the FMU did not hang within {timeout} s")


def test_sigterm_stops_a_run_whose_isolated_fmu_hangs(build_fmu, tmp_path):
    out = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-m", "astrobaby", "run", str(scenario(tmp_path, build_fmu("ode", 2, "hang")))]
        + ["-o", str(out), "--no-progress"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    )
    try:
        hung = fmu_process(psutil.Process(proc.pid))
        proc.send_signal(signal.SIGTERM)
        stdout, stderr = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == 143
    assert stderr == f"astrobaby: interrupted by SIGTERM at step {CRASH_STEP} (t={CRASH_TIME:g} s); " + (
        f"results written so far are kept -> {out}/\n"
    )
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted"
    assert summary["interrupted"] == {"signal": "SIGTERM", "step": CRASH_STEP, "time": pytest.approx(CRASH_TIME)}
    assert_sound(out, summary)
    assert not psutil.pid_exists(hung.pid)


def test_isolated_and_in_process_runs_write_the_same_files(build_fmu, tmp_path):
    path = build_fmu("ode", 2)
    out = {}
    for isolate in (False, True):
        out[isolate] = tmp_path / f"run_{isolate}"
        text = scenario(tmp_path, path, isolate=isolate, multiple=1)
        args = ["run", str(text), "-o", str(out[isolate]), "--no-progress"]
        assert main(args) == 0
    for name in ("signals.csv", "episodes.csv"):
        assert (out[True] / name).read_bytes() == (out[False] / name).read_bytes(), name
    assert len(rows(out[True] / "signals.csv")) == 401 and len(rows(out[True] / "episodes.csv")) >= 10
    assert children() == []


@pytest.mark.parametrize("fmi", [2, 3])
def test_an_isolated_fmu_is_a_slave_like_any_other(build_fmu, fmi):
    """The conformance test, state and reset included; then the values equal the in-process slave's."""
    path = str(build_fmu("ode", fmi))
    check_slave(lambda: fmu("m", {"fmu": path, "isolate": True}), inputs={"u": 0.5}, dt=0.1)
    both = [fmu("m", {"fmu": path, "start": {"a": 0.3}}), fmu("m", {"fmu": path, "start": {"a": 0.3}, "isolate": True})]
    traces = []
    for slave in both:
        slave.setup(0.0)
        try:
            trace = [slave.get(["x", "y"])]
            for k in range(20):
                slave.set({"u": 0.1 * k})
                assert slave.step(0.1 * k, 0.1) is StepStatus.OK
                trace.append(slave.get(["x", "y"]))
            traces.append(trace)
        finally:
            slave.terminate()
    assert traces[0] == traces[1]
    assert children() == []


def _bits(value) -> tuple:
    """A value as its type and bits: NaN and -0.0 compare as what they are."""
    if isinstance(value, np.ndarray):
        return ("ndarray", value.dtype.str, value.shape, value.tobytes())
    if type(value) is float:
        return ("float", struct.pack("<d", value))
    return (type(value).__name__, value)


@pytest.mark.parametrize(
    ("model", "fmi", "variant"), [("feedthrough", 3, None), ("feedthrough", 2, None), ("ode", 2, "model_exchange_only")]
)
def test_values_cross_with_their_types_and_bits(build_fmu, model, fmi, variant):
    """Float64 inputs and outputs cross as the FMU's own bytes (FMI 3 arrays too), the other types packed or
    pickled, a parameter and model exchange through the slave's own ``set``: isolated or not, the same values
    of the same types, NaN, -0.0 and 1e300 bits included, each array a part of memory of its own."""
    path = str(build_fmu(model, fmi, variant))
    if model == "ode":
        sets = [{"u": -0.0}, {"u": 1e-300}, {"u": 0.25, "a": 0.5}]  # a: a parameter
        gets = [["x", "y"]]
    else:
        reals = {"real_in": -0.0, **({"vec_in": np.array([1.5, -0.0, np.nan, 1e300])} if fmi == 3 else {})}
        others = {"int64_in": 2**40, "uint8_in": 200, "float32_in": 0.5} if fmi == 3 else {"int_in": -7}
        sets = [
            reals,
            {"real_in": float("nan")},
            {**reals, "real_in": 2.0, **others, "bool_in": True, "string_in": "héllo"},
        ]
        arrays = ["vec_out"] if fmi == 3 else []
        gets = [[*arrays, "real_out"], [*arrays, "real_out", *[k.replace("_in", "_out") for k in others], "bool_out"]]
    start = {"n": 4} if fmi == 3 and model == "feedthrough" else {}
    traces = []
    for isolate in (False, True):
        slave = fmu("f", {"fmu": path, "start": start, "isolate": isolate})
        slave.setup(0.0)
        trace, t = [], 0.0
        try:
            for _ in range(3):
                for values in sets:
                    slave.set(values)
                    assert slave.step(t, 0.1) is StepStatus.OK
                    t += 0.1
                    for names in gets:
                        got = slave.get(names)
                        arrays = [v for v in got if isinstance(v, np.ndarray)]
                        assert not any(np.shares_memory(a, b) for a in arrays for b in arrays if a is not b)
                        trace.append([_bits(v) for v in got])
        finally:
            slave.terminate()
        traces.append(trace)
    assert traces[0] == traces[1]
    assert children() == []


def test_float64_values_as_bytes(build_fmu):
    """What the isolated child uses: the FMU's float64 buffers as bytes, and where it must not."""
    s = fmu("f", {"fmu": str(build_fmu("feedthrough", 3)), "start": {"n": 3}})
    s.setup(0.0)
    try:
        assert s.set_bytes(("vec_in", "real_in"), b"xx" + struct.pack("<4d", 1.0, -2.0, 3.0, 0.5), 2)
        assert s.step(0.0, 0.1) is StepStatus.OK
        names = ["vec_out", "real_out"]
        assert s.get_bytes(names) == struct.pack("<4d", 1.0, -2.0, 3.0, 0.5)
        assert Codec(spec_of(s.get(names))).pack(s.get(names)) == s.get_bytes(names)
        assert s.get_bytes(["real_out", "int64_out"]) is None  # not all float64
        assert not s.set_bytes(("real_in", "int64_in"), struct.pack("<2d", 1.0, 2.0), 0)
        with pytest.raises(ValueError, match="24 bytes for 4 float64 values"):
            s.set_bytes(("vec_in", "real_in"), struct.pack("<3d", 1.0, 2.0, 3.0), 0)
    finally:
        s.terminate()
    ode = fmu("m", {"fmu": str(build_fmu("ode", 2))})
    me = fmu("m", {"fmu": str(build_fmu("ode", 2, "model_exchange_only"))})
    for slave in (ode, me):
        slave.setup(0.0)
    try:
        assert not ode.set_bytes(("u", "a"), struct.pack("<2d", 1.0, 2.0), 0)  # a parameter: kept for a reset
        assert ode.set_bytes(("u",), struct.pack("<d", 1.0), 0)
        assert not me.set_bytes(("u",), struct.pack("<d", 1.0), 0)  # model exchange watches its inputs
    finally:
        for slave in (ode, me):
            slave.terminate()


def test_the_child_reads_frames_however_the_pipe_cuts_them():
    """Frames split across reads, several in one read, one larger than a read: each whole, in order;
    a frame cut short by the pipe's end ends them."""
    r, w = os.pipe()
    sent = [(Op.SET, b""), (Op.STEP, b"12345"), (Op.OPEN, bytes(range(256)) * 800), (Op.GET, b"ab")]
    data = b"".join(frame(op, payload) for op, payload in sent) + frame(Op.SET, b"cut short")[:-3]

    def feed():
        with os.fdopen(w, "wb", buffering=0) as out:
            for k in range(0, len(data), 7001):  # chunks that cut headers and payloads
                out.write(data[k : k + 7001])
                time.sleep(0.001)

    writer = threading.Thread(target=feed)
    writer.start()
    try:
        got = list(_Child(r, -1, mmap.mmap(-1, STAGE_SIZE)).frames())
    finally:
        writer.join()
        os.close(r)
    assert got == sent


@pytest.mark.parametrize("shared", [True, False])
def test_ends_that_sleep_are_rung_awake(build_fmu, monkeypatch, shared):
    """Through the mailboxes or the pipes alone (``ASTROBABY_FMU_SHARED=0``, both ends): calls far apart
    (each end asleep on its pipe when the next message comes) give what they give in-process."""
    monkeypatch.setenv("ASTROBABY_FMU_SHARED", "1" if shared else "0")
    monkeypatch.setattr(protocol, "SHARED", shared)
    path = str(build_fmu("feedthrough", 2))
    traces = []
    for isolate in (False, True):
        slave = fmu("f", {"fmu": path, "isolate": isolate})
        slave.setup(0.0)
        trace = []
        try:
            for k in range(4):
                slave.set({"real_in": 0.5 * k, "string_in": "ü" * (100 * k)})
                assert slave.step(0.1 * k, 0.1) is StepStatus.OK
                trace.append(slave.get(["real_out", "string_out"]))
                time.sleep(0.01)  # far apart: the child sleeps before the next call
        finally:
            slave.terminate()
        traces.append(trace)
    assert traces[0] == traces[1]
    assert children() == []


def test_a_mailbox_rings_a_sleeping_end_and_a_large_message_goes_on_the_pipe():
    r, w = os.pipe()
    try:
        stage = mmap.mmap(-1, protocol.STAGE_SIZE)
        inbox = protocol.Mailbox(stage, protocol.ANSWERS_AT, r)
        outbox = protocol.Mailbox(stage, protocol.ANSWERS_AT, w)
        os.set_blocking(r, False)
        outbox.post(b"small")
        if protocol.SHARED:
            assert inbox.take() == b"small" and inbox.take() is None  # taken once
        else:
            assert os.read(r, 100) == b"small" and inbox.take() is None
        inbox.asleep(True)  # a receiver asleep on the pipe is rung
        outbox.post(b"rung")
        if protocol.SHARED:
            assert os.read(r, 100) == frame(Op.WAKE) and inbox.take() == b"rung"
        else:
            assert os.read(r, 100) == b"rung"
        inbox.asleep(False)
        big = bytes(protocol.MAILBOX + 1)
        writer = threading.Thread(target=outbox.post, args=(big,))
        writer.start()
        got = b""
        while len(got) < len(big):
            try:
                got += os.read(r, 1 << 16)
            except BlockingIOError:
                time.sleep(0.001)
        writer.join()
        assert got == big and inbox.take() is None
    finally:
        os.close(r)
        os.close(w)


def test_a_ring_lost_still_wakes_the_child():
    """A message posted while the child sleeps, with no ring (as a reordering could lose it): the child
    finds it when it looks at its mailbox again, within a few ms (without shared memory it comes on the pipe)."""
    r, w = os.pipe()
    stage = mmap.mmap(-1, protocol.STAGE_SIZE)
    child = _Child(r, -1, stage)
    child.waited = 1.0  # its last wait was long: it sleeps at once
    got = []
    reader = threading.Thread(target=lambda: got.append(child.receive()))
    reader.start()
    try:
        time.sleep(0.02)
        stage[protocol.COMMANDS_AT + 1] = 0  # the sender does not see it asleep: no ring
        sent = time.perf_counter()
        protocol.Mailbox(stage, protocol.COMMANDS_AT, w).post(frame(Op.STEP, b"x" * 20))
        reader.join(5)
        late = time.perf_counter() - sent
    finally:
        os.close(r)
        os.close(w)
    assert got == [frame(Op.STEP, b"x" * 20)] and late < 0.2


def test_spin_polls_until_ready_or_its_budget():
    r, w = os.pipe()
    try:
        poll = select.poll()
        poll.register(r, select.POLLIN)
        start = time.perf_counter()
        assert not spin(poll, 0.002) and time.perf_counter() - start >= 0.002
        os.write(w, b"x")
        assert spin(poll, 10.0)
    finally:
        os.close(r)
        os.close(w)


def test_step_timeout_needs_isolation(build_fmu, tmp_path, capsys):
    path = tmp_path / "s.yaml"
    path.write_text(
        f"name: t\nstep: 0.1\nstop: {{steps: 2}}\n"
        f"components:\n  m: {{type: fmu, parameters: {{fmu: '{build_fmu('ode', 2)}', step_timeout: 1.0}}}}\n"
    )
    assert main(["validate", str(path)]) == 2
    assert capsys.readouterr().err == (
        f"astrobaby: error: {path}:5: components.m.parameters.step_timeout: needs isolate: true "
        "(an FMU in the master's process cannot be stopped), got 1.0\n"
    )
    assert children() == []


def test_validate_starts_no_process(build_fmu, tmp_path, capsys):
    assert main(["validate", str(scenario(tmp_path, build_fmu("ode", 2, "segfault")))]) == 0
    assert children() == []
    assert os.path.exists(build_fmu("ode", 2, "segfault"))
