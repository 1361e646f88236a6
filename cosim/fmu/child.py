"""The process an isolated FMU runs in: one in-process FMU slave, driven by its proxy over a pipe and a mailbox.

Started by :class:`~astrobaby.cosim.fmu.isolated.IsolatedFmu` as::

    python -m astrobaby.cosim.fmu.child COMMANDS ANSWERS STAGE PARENT

(file descriptors of the command pipe, the answer pipe and the shared stage -- the Op of the call
under way and, on x86, a mailbox each way -- and the parent's pid).  The FMU is loaded and run by
the same slave classes as in-process (:func:`~astrobaby.cosim.fmu.open_slave`: fmpy, co-simulation
or model exchange); this module only moves calls and values (:mod:`~astrobaby.cosim.fmu.protocol`).
Before each call it writes the operation into the stage, so that the proxy can name the call it
died in.

The child ignores SIGINT and SIGTERM -- the parent alone decides when it ends (a Ctrl-C reaches
the whole process group) -- and asks Linux to kill it when its parent dies
(``PR_SET_PDEATHSIG``), so that it cannot outlive a master killed by SIGKILL.  It exits when the
command pipe closes or after ``TERMINATE``.
"""

from __future__ import annotations

import ctypes
import mmap
import os
import pickle
import select
import signal
import struct
import sys
import time
from typing import Any

from ..slave import Slave, StepStatus
from . import open_slave
from .protocol import (
    ANSWERS_AT,
    COMMANDS_AT,
    ERROR,
    HEADER,
    OK,
    PLAN,
    SPIN,
    STAGE_SIZE,
    STATE,
    STATUSES,
    STEP,
    TIME,
    Codec,
    Mailbox,
    Op,
    dump_error,
    frame,
    spec_of,
)

__all__ = ["main"]

_PR_SET_PDEATHSIG = 1
_CODES = {status: bytes([k]) for k, status in enumerate(STATUSES)}  # a status as its answer byte
_PACKING = (struct.error, TypeError, AttributeError, ValueError)  # values that do not fit a codec


class _Plan:
    """A list of variable names the proxy sets or gets, and the codec of its values (None: pickled)."""

    __slots__ = ("names", "keys", "codec", "tried", "raw")

    def __init__(self, names: list[str], codec: Codec | None):
        self.names, self.keys, self.tried = names, tuple(names), codec is not None
        self.learn(codec)

    def learn(self, codec: Codec | None) -> None:
        """Its values go with ``codec``; as the FMU's own float64 bytes (``raw``) when they all are float64."""
        self.codec = codec
        self.raw = codec is not None and codec.float64


class _Child:
    """Serves the proxy's operations on one slave."""

    def __init__(self, commands: int, answers: int, stage: mmap.mmap):
        self.commands = commands
        self.inbox = Mailbox(stage, COMMANDS_AT, commands)
        self.outbox = Mailbox(stage, ANSWERS_AT, answers)
        self.poll = select.poll()
        self.poll.register(commands, select.POLLIN)
        self.waited = 0.0  # s the last command took to come (the next wait spins first when that was short)
        self.stage = stage
        self.slave: Slave | None = None
        self.sets: dict[int, _Plan] = {}
        self.gets: dict[int, _Plan] = {}
        self.states: dict[int, Any] = {}
        self.next_state = 0
        self.failed: BaseException | None = None  # a set that failed: the answer to the next call
        self.answered = {
            Op.OPEN: self.open,
            Op.SETUP: lambda p: self.slave.setup(TIME.unpack(p)[0]),
            Op.GET: lambda p: self.get(PLAN.unpack(p)[0]),
            Op.STEP: self.step,
            Op.GET_STATE: self.get_state,
            Op.SET_STATE: lambda p: self.slave.set_state(self.states[STATE.unpack(p)[0]]),
            Op.RESET: lambda p: self.slave.reset(TIME.unpack(p)[0]),
            Op.TERMINATE: lambda p: self.slave.terminate() if self.slave is not None else None,
        }
        self.silent = {
            Op.SET_PLAN: self.set_plan,
            Op.SET: self.set,
            Op.GET_PLAN: self.get_plan,
            Op.FREE_STATES: self.free_states,
        }

    def serve(self) -> None:
        """Until ``TERMINATE`` is answered or the command pipe closes (the parent is gone)."""
        for op, payload in self.frames():
            self.stage[0] = op
            if op in self.silent:
                try:
                    self.silent[op](payload)
                except Exception as exc:
                    self.failed = self.failed or exc
            else:
                self.answer(op, payload)
                if op == Op.TERMINATE:
                    return
            self.stage[0] = 0

    def frames(self):
        """The proxy's frames as ``(op, payload)``, from the mailbox or the pipe, until the pipe closes (a
        frame cut short: the end); :data:`Op.WAKE` frames only woke the child."""
        buf, pos, size = b"", 0, HEADER.size
        while True:
            if len(buf) - pos >= size:
                n, op = HEADER.unpack_from(buf, pos)
                end = pos + size + n
                if len(buf) >= end:
                    if op != Op.WAKE:
                        yield op, buf[pos + size : end]
                    pos = end
                    continue
            chunk = self.receive()
            if not chunk:
                return
            buf = buf[pos:] + chunk
            pos = 0

    def receive(self) -> bytes:
        """The next message of the mailbox or what the command pipe holds (b"": closed), after a short
        spin when the last command came fast; asleep on the pipe, it looks at the mailbox again after
        1 ms, then after ever longer (a ring lost to a reordering)."""
        began = time.perf_counter()
        message = self.inbox.receive(self.waited < SPIN, self.poll, self.sleep)
        self.waited = time.perf_counter() - began
        return message

    def sleep(self) -> bytes:
        wait = 1
        while (message := self.inbox.take()) is None:
            if self.poll.poll(wait):
                return os.read(self.commands, 1 << 16)
            wait = min(2 * wait, 64)
        return message

    def answer(self, op: int, payload: bytes) -> None:
        if self.failed is not None and op != Op.TERMINATE:  # the slave is broken: say why, do nothing
            exc, self.failed = self.failed, None
            self.write(frame(ERROR, dump_error(exc)))
            return
        try:
            result = self.answered[op](payload)
        except Exception as exc:
            self.write(frame(ERROR, dump_error(exc)))
            return
        self.write(frame(OK, result if isinstance(result, bytes) else b""))

    def write(self, data: bytes) -> None:
        self.outbox.post(data)

    # -- operations ---------------------------------------------------------------------

    def open(self, payload: bytes) -> None:
        name, params, opened = pickle.loads(payload)
        self.slave = open_slave(name, params, opened)

    def set_plan(self, payload: bytes) -> None:
        pid, names, spec = pickle.loads(payload)
        self.sets[pid] = _Plan(names, Codec(spec) if spec is not None else None)

    def set(self, payload: bytes) -> None:
        (pid,) = PLAN.unpack_from(payload)
        plan = self.sets[pid]
        packed = payload[PLAN.size] == 0
        if packed and plan.raw and self.slave.set_bytes(plan.keys, payload, PLAN.size + 1):
            return
        values = plan.codec.unpack(payload, PLAN.size + 1) if packed else pickle.loads(payload[PLAN.size + 1 :])
        self.slave.set(dict(zip(plan.names, values)))

    def get_plan(self, payload: bytes) -> None:
        pid, names = pickle.loads(payload)
        self.gets[pid] = _Plan(names, None)

    def get(self, pid: int) -> bytes:
        """A get part: 0 and packed values, 1 and pickled ``(spec or None, values)``, 2 and an error."""
        plan = self.gets[pid]
        try:
            if plan.raw:
                data = self.slave.get_bytes(plan.names)
                if data is not None:
                    return b"\x00" + data
            values = self.slave.get(plan.names)
        except Exception as exc:
            return b"\x02" + dump_error(exc)
        if plan.codec is not None:
            try:
                return b"\x00" + plan.codec.pack(values)
            except _PACKING:
                return b"\x01" + pickle.dumps((None, values))
        spec = None
        if not plan.tried:
            plan.tried = True
            spec = spec_of(values)
            plan.learn(Codec(spec) if spec is not None else None)
        return b"\x01" + pickle.dumps((spec, values))

    def step(self, payload: bytes) -> bytes:
        t, dt, pid = STEP.unpack(payload)
        status = self.slave.step(t, dt)
        code = _CODES[status]
        if pid < 0 or status is StepStatus.DISCARD:  # outputs are read after a completed step only
            return code
        self.stage[0] = Op.GET
        return code + self.get(pid)

    def get_state(self, payload: bytes) -> bytes:
        sid, self.next_state = self.next_state, self.next_state + 1
        self.states[sid] = self.slave.get_state()
        return STATE.pack(sid)

    def free_states(self, payload: bytes) -> None:
        for (sid,) in STATE.iter_unpack(payload):
            self.states.pop(sid, None)


def _die_with(parent: int) -> None:
    """Be killed when the parent dies (Linux ``PR_SET_PDEATHSIG``); exit if it is gone already."""
    try:
        ctypes.CDLL(None).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):  # not Linux: the child still ends when the command pipe closes
        pass
    if os.getppid() != parent:
        os._exit(1)


def main(argv: list[str]) -> int:
    commands, answers, stage_fd, parent = map(int, argv)
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, signal.SIG_IGN)
    _die_with(parent)
    stage = mmap.mmap(stage_fd, STAGE_SIZE)
    os.close(stage_fd)
    _Child(commands, answers, stage).serve()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
