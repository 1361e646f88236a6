"""Fixed-step co-simulation algorithms: Gauss-Seidel and Jacobi, multi-rate,
step rejection with rollback, and algebraic-loop iteration.

An algorithm only decides how slaves are stepped and how values move along
connections; the clock, hooks and errors belong to :mod:`astrobaby.cosim.execution`.

* ``gauss-seidel`` (default): slaves step one after another in ``order``; a
  slave's inputs are the outputs of the slaves before it at the *end* of this
  step, and of the slaves after it at the start.  Without a given order, the
  topological order of the connection graph (cycles broken by declaration
  order).
* ``jacobi``: every slave's inputs are the outputs at the start of the step;
  all slaves step from the same values.
* Multi-rate: a slave with ``multiple = k`` steps at every k-th base step,
  over ``k * dt``; its outputs hold in between.
* Step rejection (``min_step`` set): before each step the state of every slave
  is saved; when one discards, all are rolled back and the step is retried as
  two half steps, recursively, down to ``min_step``; then a :class:`StepError`.
* Termination: a slave that returns :data:`~astrobaby.cosim.slave.StepStatus.TERMINATE`
  (an FMU that asks to end the simulation) has done its step: its outputs are
  read as after any step, the others step as usual, and :attr:`FixedStepAlgorithm.terminated`
  names the first to ask and the time -- the execution ends the run there, normally.
* Step failures: every due slave steps even when one before it fails; the
  failures of all of them (a discard, an exception) are collected and raised
  once, as one :class:`StepError` naming each slave (libcosim's
  ``fixed_step_algorithm::do_step``).
* Algebraic loops (:mod:`astrobaby.cosim.loops`): with ``iterate_loops``, after each step
  (and at initialization) the members of each loop exchange values until the
  outputs change by less than ``loop_tolerance``.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from math import isfinite
from typing import Any, Literal

import numpy as np

from .errors import AstrobabyError, SlaveError, StepError
from .loops import algebraic_loops
from .slave import StepStatus
from .system import InputPlan, System
from .variables import VarRef

__all__ = ["FixedStepAlgorithm", "Options", "topological_order", "blame"]

OK = StepStatus.OK
TERMINATE = StepStatus.TERMINATE

AlgorithmName = Literal["gauss-seidel", "jacobi"]


@contextmanager
def blame(name: str, call: str) -> Iterator[None]:
    """Turn an exception escaping a slave call into a :class:`SlaveError` naming the slave."""
    try:
        yield
    except AstrobabyError:
        raise
    except Exception as exc:
        raise SlaveError(f"{name}: {call} failed: {type(exc).__name__}: {exc}") from exc


def topological_order(names: Sequence[str], edges: Iterable[tuple[str, str]]) -> list[str]:
    """Order ``names`` so that sources come before their destinations.

    Kahn's algorithm, ties and cycles resolved by the order of ``names``
    (within a cycle, the earliest declared slave goes first).
    """
    deps = {n: set() for n in names}
    for src, dst in edges:
        if src != dst:
            deps[dst].add(src)
    order: list[str] = []
    left = list(names)
    while left:
        ready = [n for n in left if not (deps[n] - set(order))]
        pick = ready[0] if ready else left[0]
        order.append(pick)
        left.remove(pick)
    return order


class _Failures:
    """The failures of one step attempt, each naming its slave (libcosim's ``do_step``).

    ``messages`` are ``"x returned discard"`` or ``"x: what went wrong"``;
    ``cause`` is the first exception (None when every slave only discarded).
    """

    __slots__ = ("messages", "cause")

    def __init__(self) -> None:
        self.messages: list[str] = []
        self.cause: Exception | None = None

    def error(self, t: float, dt: float) -> StepError:
        """One :class:`StepError` naming every failed slave; a hint when all only discarded."""
        hint = "" if self.cause is not None else " (set step_rejection.min_step to retry with smaller steps)"
        return StepError(f"step at t={t:.6g} with dt={dt:.6g} failed: {'; '.join(self.messages)}{hint}")


def _note(failed: _Failures | None, name: str, what: StepStatus | Exception) -> _Failures:
    """``failed`` (a new one when None) plus slave ``name``'s status other than OK, or its exception."""
    failed = failed if failed is not None else _Failures()
    if isinstance(what, StepStatus):
        failed.messages.append(f"{name} returned {what.value}")
        return failed
    text = str(what) if isinstance(what, AstrobabyError) else f"{type(what).__name__}: {what}"
    failed.messages.append(f"{name}: {text}")
    if failed.cause is None:
        failed.cause = what
    return failed


def _finite(v: np.ndarray) -> bool:
    """Every element of the float array ``v`` finite: a handful of them as plain floats (NumPy's
    per-call cost is most of the time on a few elements), more at once."""
    if v.size > 64:
        return bool(np.isfinite(v).all())
    return all(map(isfinite, v.tolist() if v.ndim == 1 else v.ravel().tolist()))


def _shown(v: np.ndarray, most: int = 12) -> str:
    """A vector on one line, ``[inf, 3.14, 1.28e-05]`` (numpy's own print wraps long ones over lines)."""
    items = [f"{x:.6g}" for x in v.flat[:most]]
    return f"[{', '.join(items)}{', ...' if v.size > most else ''}]"


@dataclass(frozen=True)
class Options:
    """Options of :class:`FixedStepAlgorithm` (all off by default).

    Parameters
    ----------
    multiples : mapping of str to int
        Step multiple per slave (multi-rate); 1 when absent.
    min_step : float, optional
        Smallest step a rejected step is halved down to (s); None: no rollback.
    iterate_loops : bool
        Iterate algebraic loops to a fixed point.
    loop_tolerance : float
        Largest change of a loop output that counts as converged.
    loop_iterations : int
        Iterations before a loop is declared not converged.
    """

    multiples: Mapping[str, int] = None
    min_step: float | None = None
    iterate_loops: bool = False
    loop_tolerance: float = 1e-10
    loop_iterations: int = 100


class FixedStepAlgorithm:
    """Steps a :class:`~astrobaby.cosim.system.System` with a fixed base step.

    Parameters
    ----------
    system : System
    kind : {"gauss-seidel", "jacobi"}
    order : sequence of str, optional
        Gauss-Seidel order; default: topological order of the connections.
    read : iterable of VarRef
        Extra variables to read after each step (records, manipulators).
    options : Options
    """

    def __init__(
        self,
        system: System,
        kind: AlgorithmName = "gauss-seidel",
        order: Sequence[str] | None = None,
        read: Iterable[VarRef] = (),
        options: Options = Options(),
    ):
        if kind not in ("gauss-seidel", "jacobi"):
            raise ValueError(f"unknown algorithm {kind!r} (known: gauss-seidel, jacobi)")
        self.system = system
        self.kind = kind
        self.options = options
        names = list(system.slaves)
        self.order = list(order) if order else topological_order(names, system.edges())
        self.multiples = {n: int((options.multiples or {}).get(n, 1)) for n in names}
        self.loops = algebraic_loops(system)
        self._read = system.output_names(read)
        self._read_keys = {n: [(n, v) for v in vs] for n, vs in self._read.items()}
        self._plans: dict[str, list[InputPlan]] = {n: system.input_plans(n) for n in names}
        self._loop_outputs = [[(s, v) for s in loop for v in self._read[s]] for loop in self.loops]
        self.values: dict[tuple[str, str], Any] = {}
        self.rejected = 0
        #: (slave, time in s) of the first slave that asked to end the simulation; None while none has
        self.terminated: tuple[str, float] | None = None
        # the common case -- one rate, no rollback, no loop iteration -- takes a short path
        self._simple = (
            options.min_step is None and not options.iterate_loops and all(m == 1 for m in self.multiples.values())
        )
        self._jacobi = kind == "jacobi"
        # (name, slave, has inputs) in order: what a step walks, prepared once
        self._ordered = [(n, system.slaves[n], bool(self._plans[n])) for n in self.order]
        if options.min_step is not None:
            for n, s in system.slaves.items():
                if not s.can_get_state:
                    raise StepError(f"step rejection needs every slave to save its state; {n} cannot")

    # -- values ---------------------------------------------------------------

    def value(self, ref: VarRef) -> Any:
        """Last value read of ``ref`` (a whole variable or one element)."""
        v = self.values[(ref.component, ref.variable)]
        return v if ref.index is None else v[ref.index]

    def read_outputs(self, name: str, t: float) -> None:
        """Read the variables of slave ``name`` that anything needs; NaN is an error."""
        names = self._read[name]
        if not names:
            return
        values = self.values
        for key, v in zip(self._read_keys[name], self.system.slaves[name].get(names)):
            if type(v) is float:
                if not isfinite(v):
                    raise SlaveError(f"{key[0]}.{key[1]} is not finite at t={t:.6g}: {v}{self._feeds(key, v)}")
            elif type(v) is np.ndarray and v.dtype.kind == "f" and not _finite(v):
                raise SlaveError(f"{key[0]}.{key[1]} is not finite at t={t:.6g}: {_shown(v)}{self._feeds(key, v)}")
            values[key] = v

    def _feeds(self, key: tuple[str, str], v: Any) -> str:
        """`` (feeds g.u, h.v[2])``: the inputs the non-finite output ``key`` (value ``v``) is connected to
        -- for a vector, those its non-finite elements feed; empty when it feeds none."""
        bad = None if np.ndim(v) == 0 else set(np.flatnonzero(~np.isfinite(np.asarray(v, dtype=float))).tolist())
        inputs = [
            str(c.dest)
            for c in self.system.connections
            if (c.source.component, c.source.variable) == key
            and (c.source.index is None or bad is None or c.source.index in bad)
        ]
        return f" (feeds {', '.join(inputs)})" if inputs else ""

    def _source(self, src: tuple[str, str, int | None]) -> Any:
        v = self.values[(src[0], src[1])]
        return v if src[2] is None else v[src[2]]

    def set_inputs(self, name: str) -> None:
        """Move connected values into the inputs of slave ``name``."""
        plans = self._plans[name]
        if not plans:
            return
        values = {}
        for plan in plans:
            if plan.whole is not None:
                values[plan.variable] = self._source(plan.whole)
            else:
                buf = plan.buffer
                for k, *src in plan.elements:
                    buf[k] = self._source(src)
                values[plan.variable] = buf
        self.system.slaves[name].set(values)

    # -- life cycle -----------------------------------------------------------

    def initialize(self, start_time: float) -> None:
        """Set every slave up and make the start values consistent."""
        for name in self.order:
            with blame(name, "setup"):
                self.system.slaves[name].setup(start_time)
        self.exchange(start_time)

    def exchange(self, t: float, names: Sequence[str] | None = None) -> None:
        """Read outputs and pass them on without stepping (after setup or a reset)."""
        for name in names or self.order:
            with blame(name, "get"):
                self.read_outputs(name, t)
        for name in names or self.order:
            with blame(name, "set"):
                self.set_inputs(name)
                self.read_outputs(name, t)
        self.iterate_loops(t)

    def due(self, n: int) -> list[str]:
        """Slaves that step at base step ``n`` (multi-rate), in order."""
        return [s for s in self.order if n % self.multiples[s] == 0]

    def do_step(self, t: float, dt: float, n: int = 0) -> None:
        """Advance the slaves due at base step ``n`` from ``t``, each over its multiple of ``dt``.

        Every due slave steps; the failures -- a discard, an exception -- of all
        of them are collected and raised once, as a :class:`StepError` naming
        each slave (chained from the first exception).  With ``min_step`` set,
        a step that only discarded is rolled back and retried in halves.
        """
        if self._simple:
            failed = self._try_step(self._ordered, t, dt)
            if failed is not None:
                raise failed.error(t, dt) from failed.cause
            return
        multiples = self.multiples
        due = [e for e in self._ordered if n % multiples[e[0]] == 0]
        windows = {e[0]: (t, multiples[e[0]] * dt) for e in due}
        if self.options.min_step is None:
            failed = self._try_step(due, t, dt, windows)
            if failed is not None:
                raise failed.error(t, dt) from failed.cause
        else:
            self._step_with_rollback(due, windows)
        self.iterate_loops(t + dt)

    def _step_with_rollback(self, due: Sequence[tuple], windows: dict[str, tuple[float, float]]) -> None:
        """Try ``windows``; on a discard restore every slave and retry as two halves."""
        states = {name: slave.get_state() for name, slave, _ in due}
        values = dict(self.values)
        t, h = min(windows.values(), key=lambda w: w[1])
        failed = self._try_step(due, t, h, windows)
        if failed is None:
            return
        if failed.cause is not None:  # a broken slave: nothing to retry
            raise failed.error(t, h) from failed.cause
        self.rejected += 1
        for name, slave, _ in due:
            slave.set_state(states[name])
        self.values = values
        self.terminated = None  # a slave that asked to end in the attempt rolled back asks again, or not
        if h / 2 < self.options.min_step * (1 - 1e-12):
            raise StepError(
                f"step at t={t:.6g} rejected even at dt={h:.6g} "
                f"(min_step {self.options.min_step:g}): {'; '.join(failed.messages)}"
            )
        self._step_with_rollback(due, {s: (t0, h0 / 2) for s, (t0, h0) in windows.items()})
        if self.terminated is None:  # a slave that asked to end in the first half takes no second
            self._step_with_rollback(due, {s: (t0 + h0 / 2, h0 / 2) for s, (t0, h0) in windows.items()})

    def _ends(self, name: str, status: StepStatus, t: float) -> bool:
        """True when ``status`` is TERMINATE (noted, with the time ``t`` the slave reached): a step done."""
        if status is not TERMINATE:
            return False
        if self.terminated is None:
            self.terminated = (name, t)
        return True

    def _try_step(
        self, due: Sequence[tuple], t: float, dt: float, windows: Mapping[str, tuple[float, float]] | None = None
    ) -> _Failures | None:
        """One attempt: every slave of ``due`` (``(name, slave, has inputs)``, in order) steps.

        Each steps over ``(t, dt)``, or over its ``windows`` entry when given.  A
        slave that fails -- discards, or raises while its inputs are set, it steps
        or its outputs are read -- does not stop the others.  Returns the
        failures, None on success; nothing is allocated unless a slave fails.
        """
        failed: _Failures | None = None
        if self._jacobi:  # all inputs first, then all steps, then all outputs
            for name, _, inputs in due:
                if inputs:
                    try:
                        self.set_inputs(name)
                    except Exception as exc:
                        failed = _note(failed, name, exc)
            for name, slave, _ in due:
                if windows is not None:
                    t, dt = windows[name]
                try:
                    status = slave.step(t, dt)
                    if status is not OK and not self._ends(name, status, t + dt):
                        failed = _note(failed, name, status)
                except Exception as exc:
                    failed = _note(failed, name, exc)
            if failed is None:
                for name, _, _ in due:
                    if windows is not None:
                        t, dt = windows[name]
                    try:
                        self.read_outputs(name, t + dt)
                    except Exception as exc:
                        failed = _note(failed, name, exc)
            return failed
        for name, slave, inputs in due:  # Gauss-Seidel: each slave's inputs, step, outputs
            if windows is not None:
                t, dt = windows[name]
            try:
                if inputs:
                    self.set_inputs(name)
                status = slave.step(t, dt)
                if status is OK or self._ends(name, status, t + dt):
                    self.read_outputs(name, t + dt)
                else:
                    failed = _note(failed, name, status)
            except Exception as exc:
                failed = _note(failed, name, exc)
        return failed

    def iterate_loops(self, t: float) -> None:
        """Exchange values around each algebraic loop until they settle (if asked to)."""
        if not self.options.iterate_loops:
            return
        for loop, outputs in zip(self.loops, self._loop_outputs):
            for _ in range(self.options.loop_iterations):
                before = [np.array(self.values[k], dtype=float) for k in outputs]
                for name in loop:
                    with blame(name, "set"):
                        self.set_inputs(name)
                        self.read_outputs(name, t)
                change = max(
                    (
                        float(np.max(np.abs(np.asarray(self.values[k], dtype=float) - b)))
                        for k, b in zip(outputs, before)
                    ),
                    default=0.0,
                )
                if change <= self.options.loop_tolerance:
                    break
            else:
                raise StepError(
                    f"algebraic loop {', '.join(loop)} did not converge in "
                    f"{self.options.loop_iterations} iterations at t={t:.6g} (last change {change:.3g})"
                )
