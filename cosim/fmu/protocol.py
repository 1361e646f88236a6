"""The wire between an isolated FMU's proxy and its child process: frames, operations, value codecs.

Both ends are :mod:`~astrobaby.cosim.fmu.isolated` (the proxy, in the master's process) and
:mod:`~astrobaby.cosim.fmu.child` (the process that runs the FMU).  Two pipes, one each way.  A
frame is a 5-byte header -- the payload's length (uint32) and an :class:`Op` (or, from the
child, :data:`OK` / :data:`ERROR`) -- then the payload.  The proxy sends the operations that
need no answer (``SET``, the plans, ``FREE_STATES``) with the next one that does, so that a
step of the master -- inputs, ``doStep``, outputs -- is one message each way: the
child answers ``STEP`` with the outputs the proxy asked for last (``get`` then costs nothing).

On x86 (:data:`SHARED`) a message of up to :data:`MAILBOX` bytes goes through shared memory instead
(a :class:`Mailbox` each way, in the stage the child also names its current call in), and the pipes
carry the larger ones, the rings of a sleeping end and the end of a process.  Each end waits for the
other by looking for a message without sleeping for up to :data:`SPIN` before it blocks on its pipe,
when its last wait was that short: a process woken from a blocking read costs more than a plant's step
here (9-14 µs a round trip against about 3 µs polled), and an end whose waits are long (a child
between the steps of a master that runs a learner) does not spin.

Values go as struct-packed bytes when a list of them has a fixed layout (floats, ints, bools,
1-D numeric arrays: a :class:`Codec`), else pickled.  Unpacked values have the types the
in-process slave gives and takes (a Python ``float`` for a scalar, a NumPy array for a vector),
and the same bits: isolated and in-process runs give the same results.
"""

from __future__ import annotations

import enum
import mmap
import os
import pickle
import platform
import struct
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from .. import errors
from ..errors import SlaveError
from ..slave import StepStatus

__all__ = [
    "Op",
    "HEADER",
    "OK",
    "ERROR",
    "STEP",
    "TIME",
    "PLAN",
    "STATE",
    "STATUSES",
    "STAGE_SIZE",
    "SPIN",
    "MAILBOX",
    "COMMANDS_AT",
    "ANSWERS_AT",
    "SHARED",
    "Mailbox",
    "write_all",
    "spin",
    "Codec",
    "spec_of",
    "frame",
    "dump_error",
    "load_error",
]


class Op(enum.IntEnum):
    """What the proxy asks of the child (the payload in parentheses)."""

    OPEN = 1  #: make the in-process slave (pickled name, parameters, opened FMU); answered
    SETUP = 2  #: ``setup`` (:data:`TIME`); answered
    SET_PLAN = 3  #: a list of input names and its codec spec (pickled id, names, spec)
    SET = 4  #: ``set`` (:data:`PLAN` id, then 0 and packed values, or 1 and pickled values)
    GET_PLAN = 5  #: a list of output names (pickled id, names)
    GET = 6  #: ``get`` (:data:`PLAN` id); answered with a get part
    STEP = 7  #: ``step`` (:data:`STEP`); answered with a status byte and, for plan id >= 0, a get part
    GET_STATE = 8  #: answered with a :data:`STATE` id
    SET_STATE = 9  #: (:data:`STATE` id); answered
    FREE_STATES = 10  #: (:data:`STATE` ids)
    RESET = 11  #: ``reset`` (:data:`TIME`); answered
    TERMINATE = 12  #: ``terminate``; answered, then the child exits
    WAKE = 13  #: on a pipe only, either way: a message waits in the :class:`Mailbox` of the end that slept


HEADER = struct.Struct("<IB")
OK, ERROR = 0, 1  # the child's answer: done (payload: the result), or failed (payload: :func:`dump_error`)
STEP = struct.Struct("<ddi")  # t, dt, the get plan whose values come with the answer (-1: none)
TIME = struct.Struct("<d")
PLAN = struct.Struct("<H")
STATE = struct.Struct("<I")
STATUSES = list(StepStatus)  # a status byte is an index into this list
#: s an end polls for a message without sleeping before it blocks, when its last wait took less than that
SPIN = 50e-6
#: bytes a message may have to go through a :class:`Mailbox` (a larger one goes on the pipe)
MAILBOX = 1 << 16
_BOX = struct.Struct("<BBxxI")  # a mailbox's head: its sequence byte, the receiver asleep, the message's length
_LENGTH = struct.Struct("<I")
COMMANDS_AT = 8  # the shared stage: [0] the Op the child is in (0: between calls), for the message if it dies,
ANSWERS_AT = COMMANDS_AT + _BOX.size + MAILBOX  # then the commands' mailbox and the answers'
STAGE_SIZE = ANSWERS_AT + _BOX.size + MAILBOX
#: messages go through shared memory where a core sees another's stores in the order they were made
#: (x86's total store order), through the pipes alone elsewhere or with ``ASTROBABY_FMU_SHARED=0``
SHARED = platform.machine().lower() in ("x86_64", "amd64") and os.environ.get("ASTROBABY_FMU_SHARED") != "0"
_FENCE = threading.Lock()


def _new_fence() -> None:  # a process forked while a thread held the lock would deadlock at its first fence
    global _FENCE
    _FENCE = threading.Lock()


os.register_at_fork(after_in_child=_new_fence)

#: NumPy dtype (without byte order) -> struct format character
_CHARS = {
    "f8": "d",
    "f4": "f",
    "i1": "b",
    "u1": "B",
    "i2": "h",
    "u2": "H",
    "i4": "i",
    "u4": "I",
    "i8": "q",
    "u8": "Q",
    "b1": "?",
}


def spin(poll, budget: float) -> bool:
    """Poll (a ``select.poll`` of one pipe) without sleeping for up to ``budget`` s; True when it is ready."""
    ready, clock = poll.poll, time.perf_counter
    end = clock() + budget
    while not ready(0):
        if clock() >= end:
            return False
    return True


def _fence() -> None:
    """A full memory barrier (an uncontended lock's atomic exchange): a store before it is seen before a
    load after it, which x86 would otherwise reorder."""
    _FENCE.acquire()
    _FENCE.release()


def write_all(fd: int, data: bytes) -> None:
    """All of ``data`` into the pipe ``fd`` (a large message in parts, as the other end reads)."""
    sent = os.write(fd, data)
    if sent < len(data):
        with memoryview(data) as view:
            while sent < len(data):
                sent += os.write(fd, view[sent:])


class Mailbox:
    """One direction's messages through the shared stage (:data:`SHARED`), beside its pipe.

    The sender writes a message of up to :data:`MAILBOX` bytes and then changes the sequence byte; the
    receiver looks at that byte while it spins, and before it sleeps on the pipe it says so in the
    mailbox, so that a sender that sees it rings: a :data:`Op.WAKE` frame on the pipe.  A larger
    message, or any message where :data:`SHARED` is false, goes on the pipe itself.  One message is
    under way each way at a time (the proxy sends a call, the child answers it), so a message is never
    written over before it was read.  A receiver that sleeps looks again after a short while, so that
    a ring lost to a reordering cannot keep it waiting for more than that.
    """

    def __init__(self, stage: mmap.mmap, at: int, fd: int):
        self.stage, self.at, self.fd = stage, at, fd
        self.sent = self.seen = 0

    def post(self, data: bytes) -> None:
        """Send ``data`` (whole frames) through the mailbox, or on the pipe."""
        n, m, at = len(data), self.stage, self.at
        if not SHARED or n > MAILBOX:
            write_all(self.fd, data)
            return
        start = at + _BOX.size
        m[start : start + n] = data
        _LENGTH.pack_into(m, at + 4, n)
        self.sent = self.sent % 255 + 1
        m[at] = self.sent  # last: a receiver that sees it sees the message (the sleeping byte is the receiver's)
        _fence()
        if m[at + 1]:
            write_all(self.fd, frame(Op.WAKE))

    def take(self) -> bytes | None:
        """The message the mailbox received since the last one taken, or None."""
        m, at = self.stage, self.at
        seq = m[at]
        if seq == self.seen:
            return None
        self.seen = seq
        start = at + _BOX.size
        return m[start : start + _LENGTH.unpack_from(m, at + 4)[0]]

    def spin(self, budget: float, poll) -> bytes | None:
        """:meth:`take` without sleeping for up to ``budget`` s (with :data:`SHARED` false: until ``poll``,
        the pipe's, is ready, and None)."""
        if not SHARED:
            spin(poll, budget)
            return None
        take, clock = self.take, time.perf_counter
        end = clock() + budget
        while (message := take()) is None:
            if clock() >= end:
                return None
        return message

    def receive(self, spin_first: bool, poll, sleep: Callable[[], bytes | None]) -> bytes | None:
        """The next message: taken at once, after a spin of :data:`SPIN` (when ``spin_first``), or by
        ``sleep`` (the end's own wait on its pipe, which takes it from the mailbox or the pipe) with the
        receiver said to be asleep meanwhile."""
        message = self.take()
        if message is None and spin_first:
            message = self.spin(SPIN, poll)
        if message is None:
            self.asleep(True)
            try:
                message = sleep()
            finally:
                self.asleep(False)
        return message

    def asleep(self, flag: bool) -> None:
        """Say that the receiver sleeps on the pipe (True) or is awake again."""
        self.stage[self.at + 1] = flag
        _fence()


def frame(op: int, payload: bytes = b"") -> bytes:
    """One frame: the header, then ``payload``."""
    return HEADER.pack(len(payload), op) + payload


def spec_of(values: Sequence[Any]) -> list | None:
    """The codec spec of a list of values, None when one of them has no fixed layout (a string).

    Per value: ``"d"`` (a float), ``"q"`` (an int), ``"?"`` (a bool), or ``(dtype, n)`` for a
    1-D NumPy array of ``n`` numbers.
    """
    spec: list = []
    for v in values:
        if type(v) is float:
            spec.append("d")
        elif type(v) is bool:
            spec.append("?")
        elif type(v) is int:
            spec.append("q")
        elif isinstance(v, np.ndarray) and v.ndim == 1 and v.dtype.str[1:] in _CHARS:
            spec.append((v.dtype.str, v.size))
        else:
            return None
    return spec


class Codec:
    """Packs and unpacks a list of values of one fixed layout (a :func:`spec_of` spec) with one ``struct``.

    ``pack`` raises ``struct.error`` (or ``TypeError``, ``AttributeError``) for values that do not
    fit the layout -- an int beyond int64, a list where an array was -- and the caller pickles them.
    """

    def __init__(self, spec: list):
        self.spec = spec
        self._arrays = any(not isinstance(s, str) for s in spec)
        fmt = "".join(s if isinstance(s, str) else f"{s[1]}{_CHARS[s[0][1:]]}" for s in spec)
        self.struct = struct.Struct("<" + fmt)
        #: every value float64: the packed bytes are the values' float64 bytes in order
        self.float64 = all(s == "d" or (not isinstance(s, str) and s[0] == "<f8") for s in spec)
        #: per value, its first number and its length (None: a scalar)
        self._items, k = [], 0
        for s in spec:
            n = None if isinstance(s, str) else s[1]
            self._items.append((k, n))
            k += n or 1

    def pack(self, values: Sequence[Any]) -> bytes:
        if not self._arrays:
            return self.struct.pack(*values)
        flat: list = []
        for s, v in zip(self.spec, values):
            if isinstance(s, str):
                flat.append(v)
            else:
                flat.extend(v.tolist())
        return self.struct.pack(*flat)

    def unpack(self, data: bytes, offset: int = 0) -> list:
        flat = self.struct.unpack_from(data, offset)
        if not self._arrays:
            return list(flat)
        if self.float64:  # the arrays as slices of one copy of the numbers (each its own part of it)
            block = np.frombuffer(data, "<f8", len(flat), offset).copy()
            return [flat[k] if n is None else block[k : k + n] for k, n in self._items]
        out, k = [], 0
        for s in self.spec:
            if isinstance(s, str):
                out.append(flat[k])
                k += 1
            else:
                out.append(np.array(flat[k : k + s[1]], dtype=s[0]))
                k += s[1]
        return out


def dump_error(exc: BaseException) -> bytes:
    """An exception of the child as the payload of an :data:`ERROR` answer: its class name and message."""
    return pickle.dumps((type(exc).__name__, str(exc)))


def load_error(payload: bytes) -> Exception:
    """The exception for an :data:`ERROR` answer: the project's error of that name with the same message
    (an :class:`~astrobaby.cosim.errors.FmuError` stays one), any other as a
    :class:`~astrobaby.cosim.errors.SlaveError` ``"ValueError: ..."``, as the master names it in-process."""
    name, message = pickle.loads(payload)
    cls = getattr(errors, name, None)
    if isinstance(cls, type) and issubclass(cls, errors.AstrobabyError):
        return cls(message)
    return SlaveError(f"{name}: {message}")
