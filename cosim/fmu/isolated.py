"""An FMU in a child process of its own: :class:`IsolatedFmu` (``isolate: true``), after libcosim's proxy-fmu.

Third-party FMUs are native code of unknown quality: one that segfaults, calls ``abort()`` or
``exit()``, or never returns would take the master down with it -- no summary, no message, a
hung run that ignores Ctrl-C.  An isolated FMU runs in a child process
(:mod:`~astrobaby.cosim.fmu.child`) that loads and runs it with the same slave classes as
in-process; this proxy, in the master's process, is its Slave and forwards every call over a
pipe, or on x86 through a mailbox in shared memory (:mod:`~astrobaby.cosim.fmu.protocol`).
Variables and start values are checked here, from the model description, before any process
starts (``validate`` starts none); the child is started by :meth:`IsolatedFmu.setup` and takes the
FMU as the proxy extracted it.

- The child dying in a call -- a signal, an exit -- is an :class:`~astrobaby.cosim.errors.FmuError`
  naming the component, the FMI call it was in and the simulation time:
  ``FMU plant.fmu: the process of isolated component plant died of SIGSEGV in fmi2DoStep at t=0.3``.
- ``step_timeout`` (s) bounds every call: one that does not return in time has its process
  killed and is such an error too (``... fmi2DoStep at t=0.3 did not return within step_timeout 0.5 s``).
- A stop request (SIGINT, SIGTERM: :meth:`~astrobaby.cosim.slave.Slave.interrupt`) gives the call
  in progress :data:`INTERRUPT_GRACE` more seconds; then its process is killed and the call
  abandoned (:class:`~astrobaby.cosim.errors.StepInterrupted`): the run ends as interrupted.
  While it waits the proxy polls the pipe in slices of :data:`POLL_SLICE`, so that it sees it
  (after a short spin, :data:`~astrobaby.cosim.fmu.protocol.SPIN`, when the last answer came that fast).
- The child is killed and reaped on every path: after an error, a timeout, an interrupt, a
  second signal (``KeyboardInterrupt``), when the proxy is collected or Python exits; the child
  itself dies with its parent (``PR_SET_PDEATHSIG``), also when the master is killed by SIGKILL.

The same FMU gives the same results isolated or not (values cross the pipe with their bits).
What isolation costs per step is measured by ``benchmarks/fmu_isolation.py``.
"""

from __future__ import annotations

import math
import mmap
import os
import pickle
import select
import signal
import struct
import subprocess
import sys
import time
import weakref
from collections.abc import Mapping, Sequence
from typing import Any

from ..errors import FmuError, StepInterrupted
from ..slave import Slave, StepStatus, Variable
from .base import FmuBase
from .protocol import (
    ANSWERS_AT,
    COMMANDS_AT,
    ERROR,
    HEADER,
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
    frame,
    load_error,
)

__all__ = ["IsolatedFmu", "INTERRUPT_GRACE", "POLL_SLICE"]

#: s a call may still take after the run was asked to stop, before its process is killed
INTERRUPT_GRACE = 1.0
#: s between two looks at a stop request while the proxy waits for its child
POLL_SLICE = 0.05
#: s a child that was told to terminate is given to exit before it is killed
EXIT_WAIT = 5.0
_SLICE_MS = math.ceil(POLL_SLICE * 1000)


class _State:
    """An FMU state kept in the child, by id; freed there when no longer referenced."""

    __slots__ = ("id", "__weakref__")

    def __init__(self, sid: int, pending: list[int]):
        self.id = sid
        weakref.finalize(self, pending.append, sid)  # sent with the next call (a finalizer may run mid-call)


class _SetPlan:
    """A list of input names the child knows by ``id``; ``codec`` None when its values go pickled."""

    __slots__ = ("id", "codec", "head")

    def __init__(self, pid: int, spec: list | None):
        self.id = pid
        self.codec = Codec(spec) if spec is not None else None
        size = self.codec.struct.size if self.codec is not None else 0
        self.head = HEADER.pack(PLAN.size + 1 + size, Op.SET) + PLAN.pack(pid) + b"\x00"


class IsolatedFmu(Slave):
    """An FMU run in a child process; a Slave like the in-process one.  See the module docstring."""

    def __init__(self, local: FmuBase, step_timeout: float | None = None):
        self.name = local.name
        #: the in-process slave, never set up: variables, start values, the extracted FMU for the child
        self.local = local
        self.timeout = step_timeout
        self.where = self.local.where
        self.opened = self.local.opened
        self._p = f"fmi{self.opened.version}"
        self._proc: subprocess.Popen | None = None
        self._ended: weakref.finalize | None = None
        self._gone: str | None = None  # why the child is no more
        self._time = 0.0
        self._asked_at: float | None = None  # when the run was asked to stop
        self._outbox = bytearray()  # frames that need no answer, sent with the next call that does
        self._set_plans: dict[tuple, _SetPlan] = {}
        self._get_plans: dict[tuple, int] = {}
        self._get_codecs: dict[int, Codec | None] = {}
        self._last_get: tuple = (None, -1)  # (names list, plan id): the master asks with the same list
        self._ahead: tuple | None = None  # (plan id, values or an exception): outputs fetched with the step
        self._last_set: tuple = ()
        self._free: list[int] = []
        self._waited = 0.0  # s the last answer took (the next wait spins first when that was short)

    # -- Slave ------------------------------------------------------------------------

    def variables(self) -> Sequence[Variable]:
        return self.local.variables()

    @property
    def can_get_state(self) -> bool:
        return self.local.can_get_state

    def setup(self, start_time: float) -> None:
        self._start()
        self._call(Op.OPEN, pickle.dumps((self.name, self.local.params, self.opened)), timeout=None)
        self._time = start_time
        self._call(Op.SETUP, TIME.pack(start_time))

    def set(self, values: Mapping[str, Any]) -> None:
        keys = tuple(values)
        plan = self._set_plans.get(keys)
        if plan is None:
            plan = self._set_plans[keys] = self._set_plan(keys)
        items = list(values.values())
        try:
            self._outbox += plan.head + plan.codec.pack(items)  # a fixed length: the header is prepared
        except _PACKING:  # not all real, or values that do not fit the declared layout: as they are, pickled
            self._outbox += frame(Op.SET, PLAN.pack(plan.id) + b"\x01" + pickle.dumps(items))
        self._last_set = keys
        self._ahead = None

    def step(self, t: float, dt: float) -> StepStatus:
        pid = self._last_get[1]
        answer = self._call(Op.STEP, STEP.pack(t, dt, pid), at=t)
        status = STATUSES[answer[0]]
        self._time = t + dt
        if len(answer) > 1:
            self._ahead = (pid, self._get_part(pid, answer, 1))
        return status

    def get(self, names: Sequence[str]) -> list[Any]:
        if names is self._last_get[0]:
            pid = self._last_get[1]
        else:
            pid = self._get_plan(tuple(names))
            self._last_get = (names, pid)
        ahead, self._ahead = self._ahead, None
        if ahead is not None and ahead[0] == pid:
            values = ahead[1]
        else:
            values = self._get_part(pid, self._call(Op.GET, PLAN.pack(pid)), 0)
        if isinstance(values, Exception):
            raise values
        return values

    def get_state(self) -> Any:
        if not self.can_get_state:
            return super().get_state()
        return _State(STATE.unpack(self._call(Op.GET_STATE))[0], self._free)

    def set_state(self, state: Any) -> None:
        if not self.can_get_state:
            return super().set_state(state)
        self._ahead = None
        self._call(Op.SET_STATE, STATE.pack(state.id))

    def reset(self, start_time: float) -> None:
        self._ahead = None
        self._time = start_time
        self._call(Op.RESET, TIME.pack(start_time))

    def interrupt(self) -> None:
        self._asked_at = time.monotonic()

    def terminate(self) -> None:
        try:
            if self._proc is not None and self._gone is None:
                try:
                    self._call(Op.TERMINATE)
                except StepInterrupted:  # killed after the grace: nothing left to terminate
                    return
                self._gone = "terminated"
                try:
                    self._proc.wait(EXIT_WAIT)
                except subprocess.TimeoutExpired:
                    pass  # killed below
        finally:
            if self._ended is not None:
                self._ended()  # reaps the child (killed if it does not exit by itself)
            self.local.terminate()  # the extracted FMU

    # -- the child --------------------------------------------------------------------

    def _start(self) -> None:
        commands, self._commands = os.pipe()
        self._answers, answers = os.pipe()
        stage = os.memfd_create("astrobaby-fmu-stage")
        try:
            os.ftruncate(stage, STAGE_SIZE)
            self._stage = mmap.mmap(stage, STAGE_SIZE)
            self._to_child = Mailbox(self._stage, COMMANDS_AT, self._commands)
            self._from_child = Mailbox(self._stage, ANSWERS_AT, self._answers)
            argv = [sys.executable, "-m", "astrobaby.cosim.fmu.child", str(commands), str(answers), str(stage)]
            self._proc = subprocess.Popen(
                [*argv, str(os.getpid())],
                pass_fds=(commands, answers, stage),
                stdin=subprocess.DEVNULL,
                process_group=0,  # a Ctrl-C at the terminal goes to the master, which decides
            )
        finally:
            for fd in (commands, answers, stage):
                os.close(fd)
        self._ended = weakref.finalize(self, _end, self._proc, self._commands, self._answers)
        self._poll = select.poll()
        self._poll.register(self._answers, select.POLLIN)

    def _call(self, op: Op, payload: bytes = b"", at: float | None = None, timeout: Any = ...) -> bytes:
        """Send ``op`` (after the frames waiting in the outbox) and wait for its answer; its payload."""
        if self._gone is not None:
            raise FmuError(f"{self.where}: the process of isolated component {self.name} is gone ({self._gone})")
        out = self._outbox
        if self._free:
            out += frame(Op.FREE_STATES, b"".join(STATE.pack(s) for s in self._free))
            self._free.clear()
        out += HEADER.pack(len(payload), op)
        out += payload
        try:
            self._to_child.post(out)
            out.clear()
            kind, answer = self._wait(self.timeout if timeout is ... else timeout)
        except BrokenPipeError:
            kind, answer = None, b""
        except (FmuError, StepInterrupted):
            raise
        except BaseException:  # a second signal (KeyboardInterrupt) while waiting: no child left behind
            self._kill("the run was interrupted")
            raise
        if kind is None:
            raise self._died(op, at)
        if kind == ERROR:
            raise load_error(answer)
        return answer

    def _wait(self, timeout: float | None) -> tuple[int | None, bytes]:
        """The next answer (kind, payload); (None, b"") when the child is gone.  Raises on a timeout or
        when the run was asked to stop more than :data:`INTERRUPT_GRACE` ago (the child then killed)."""
        began = time.perf_counter()
        message = self._from_child.receive(self._waited < SPIN, self._poll, lambda: self._sleep(timeout))
        if message is None:
            return None, b""
        self._waited = time.perf_counter() - began
        n, kind = HEADER.unpack_from(message)
        return kind, message[HEADER.size : HEADER.size + n]  # one answer is outstanding at a time

    def _sleep(self, timeout: float | None) -> bytes | None:
        """The answer's frame, waited for asleep on the pipe (the mailbox looked at again after 1 ms, then
        after ever longer, up to :data:`POLL_SLICE`); None when the child is gone."""
        buf, start, wait, step = b"", None, 1, 1
        while True:
            message = self._from_child.take()
            if message is not None:
                return message
            if self._poll.poll(wait):
                chunk = os.read(self._answers, 1 << 16)
                if not chunk:
                    return None
                buf += chunk
                while len(buf) >= HEADER.size:  # the rings skipped, the answer once it is whole
                    n, kind = HEADER.unpack_from(buf)
                    if len(buf) < HEADER.size + n:
                        break
                    if kind != Op.WAKE:
                        return buf[: HEADER.size + n]
                    buf = buf[HEADER.size + n :]
                continue
            now = time.monotonic()
            if start is None:  # not at once: the slow path, where the clock matters
                start = now - wait / 1000
            step = wait = min(2 * step, _SLICE_MS)
            if self._asked_at is not None and now >= max(start, self._asked_at) + INTERRUPT_GRACE:
                call = self._call_name(self._stage[0])
                self._kill(f"killed in {call}: the run was interrupted")
                raise StepInterrupted(f"{self.name}: {call} abandoned at t={self._time:.6g}")
            if timeout is not None:
                if now >= start + timeout:
                    call = self._call_name(self._stage[0])
                    self._kill(f"killed in {call} after step_timeout {timeout:g} s")
                    raise FmuError(
                        f"{self.where}: {call} of isolated component {self.name} at t={self._time:.6g} did not "
                        f"return within step_timeout {timeout:g} s; its process was killed"
                    )
                wait = max(1, min(step, math.ceil((start + timeout - now) * 1000)))

    def _died(self, op: Op, at: float | None) -> FmuError:
        """The error for a child that is gone in the middle of ``op``."""
        call = self._call_name(self._stage[0] or op)
        try:
            self._proc.wait(EXIT_WAIT)  # it closed the pipe: it is exiting
        except subprocess.TimeoutExpired:
            pass
        self._ended()
        code = self._proc.returncode
        how = f"died of {_signal_name(-code)}" if code < 0 else f"exited with code {code}"
        self._gone = f"it {how} in {call}"
        t = self._time if at is None else at
        return FmuError(f"{self.where}: the process of isolated component {self.name} {how} in {call} at t={t:.6g}")

    def _kill(self, why: str) -> None:
        self._gone = why
        if self._ended is not None:
            self._ended()

    def _call_name(self, op: int) -> str:
        """The FMI call(s) behind operation ``op``, for a message."""
        p, cs, v3 = self._p, self.local.interface == "cs", self.opened.version == 3
        if op == Op.SET:
            return self._typed(p + "Set", self._last_set)
        if op == Op.GET:
            return self._typed(p + "Get", self._last_get[0] or ())
        if op == Op.STEP:
            if cs:
                return f"{p}DoStep"
            return f"{p}{'GetContinuousStateDerivatives' if v3 else 'GetDerivatives'} or another call of a CVode step"
        state = "State" if v3 else "state"
        instantiate = ("InstantiateCoSimulation" if cs else "InstantiateModelExchange") if v3 else "Instantiate"
        names = {
            Op.OPEN: "no FMI call (reading the model description)",
            Op.SETUP: f"setup (loading the binary, {p}{instantiate} to {p}ExitInitializationMode)",
            Op.GET_STATE: f"{p}GetFMU{state}",
            Op.SET_STATE: f"{p}SetFMU{state}",
            Op.FREE_STATES: f"{p}FreeFMU{state}",
            Op.RESET: f"{p}Reset (or the initialization after it)",
            Op.TERMINATE: f"{p}Terminate or {p}FreeInstance",
        }
        return names.get(op, "no FMI call (between calls)")

    def _typed(self, verb: str, names: Sequence[str]) -> str:
        """``fmi2SetReal``, ``fmi3GetFloat64/fmi3GetInt32``: the calls for ``names``' FMI types."""
        types = dict.fromkeys(self.local.fmi_type(n) for n in names) or {"Real" if self._p == "fmi2" else "Float64": 0}
        return "/".join(verb + t for t in types)

    # -- plans ------------------------------------------------------------------------

    def _set_plan(self, keys: tuple) -> _SetPlan:
        """A new set plan for the input names ``keys``: packed when every input is real, else pickled."""
        spec: list | None = []
        for name in keys:
            v = self.local.variable(name)
            if v.type != "real" or len(v.shape) > 1:
                spec = None
                break
            spec.append("d" if v.shape == () else ("<f8", v.shape[0]))
        plan = _SetPlan(len(self._set_plans), spec)
        self._outbox += frame(Op.SET_PLAN, pickle.dumps((plan.id, list(keys), spec)))
        return plan

    def _get_plan(self, key: tuple) -> int:
        pid = self._get_plans.get(key)
        if pid is None:
            pid = self._get_plans[key] = len(self._get_plans)
            self._get_codecs[pid] = None
            self._outbox += frame(Op.GET_PLAN, pickle.dumps((pid, list(key))))
        return pid

    def _get_part(self, pid: int, data: bytes, at: int) -> list | Exception:
        """The values (or the error) of a get part of an answer, from offset ``at``."""
        tag = data[at]
        if tag == 0:
            return self._get_codecs[pid].unpack(data, at + 1)
        if tag == 1:
            spec, values = pickle.loads(data[at + 1 :])
            if spec is not None:
                self._get_codecs[pid] = Codec(spec)
            return values
        return load_error(data[at + 1 :])


_PACKING = (struct.error, AttributeError, TypeError, ValueError, OverflowError)  # values that do not fit a codec


def _end(proc: subprocess.Popen, *fds: int) -> None:
    """Kill the child if it still runs, reap it, close the pipes (once: a ``weakref.finalize``)."""
    if proc.poll() is None:
        proc.kill()
    proc.wait()
    for fd in fds:
        os.close(fd)


def _signal_name(number: int) -> str:
    try:
        return signal.Signals(number).name
    except ValueError:
        return f"signal {number}"
