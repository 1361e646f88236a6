"""An execution: the clock, the hooks and the error rule around an algorithm.

Time is ``start_time + n * step_size`` with an integer step count ``n``, never
a running float sum; a run that continues an earlier one starts at that run's
step (``first_step``).  Each step::

    manipulator.step_commencing(execution)   # writers: episode resets, events
    algorithm.do_step(t, dt)                 # slaves step, values move
    observer.step_complete(execution)        # readers: recorder, progress

The run ends after ``steps`` steps, when a manipulator says it is done, when
a slave asked to end the simulation (:attr:`Execution.terminated`: the step in
which it asked is complete and observed), or when it was asked to stop
(:meth:`Execution.stop`, e.g. from a signal handler: between two steps,
:attr:`Execution.interrupted`; or inside one, when a slave abandons a call that does not
return, :class:`~astrobaby.cosim.errors.StepInterrupted`: that step is not taken).  Whatever happens,
:meth:`Execution.close` tells every manipulator the run ends (the last moment it
sees the slaves), then terminates every slave and ends every observer, so
results written so far stay on disk.
"""

from __future__ import annotations

import gc
from collections.abc import Sequence
from typing import Any

from .algorithm import FixedStepAlgorithm
from .errors import SlaveError, StepInterrupted

__all__ = ["Execution", "Observer", "Manipulator"]


class Observer:
    """Reads the execution; every hook is a no-op by default."""

    def simulation_initialized(self, execution: Execution) -> None: ...

    def step_complete(self, execution: Execution) -> None: ...

    def simulation_ended(self, execution: Execution, error: BaseException | None) -> None: ...


class Manipulator:
    """Writes to slaves between steps; every hook is a no-op by default."""

    def simulation_initialized(self, execution: Execution) -> None: ...

    def step_commencing(self, execution: Execution) -> None: ...

    def done(self, execution: Execution) -> bool:
        """True to end the run (e.g. all episodes are over)."""
        return False

    def simulation_ending(self, execution: Execution, error: BaseException | None) -> None:
        """The run ends (``error``: why, or None), before any slave is terminated."""


class Execution:
    """Runs an algorithm from ``start_time`` with a fixed ``step_size`` (s), from step ``first_step``
    (0, or the step at which the run it continues was cut: the clock then starts at
    ``start_time + first_step * step_size``)."""

    def __init__(
        self,
        algorithm: FixedStepAlgorithm,
        step_size: float,
        start_time: float = 0.0,
        observers: Sequence[Observer] = (),
        manipulators: Sequence[Manipulator] = (),
        first_step: int = 0,
    ):
        if not step_size > 0:
            raise ValueError(f"step size must be > 0, got {step_size}")
        self.algorithm = algorithm
        self.step_size = float(step_size)
        self.start_time = float(start_time)
        self.observers = list(observers)
        self.manipulators = list(manipulators)
        self.first_step = int(first_step)
        self.n = self.first_step
        #: why the run was asked to stop (:meth:`stop`), None while it was not
        self.stop_request: str | None = None
        #: the stop request that ended the run before its last step; None when it ran to its end
        self.interrupted: str | None = None
        self._closed = False

    @property
    def time(self) -> float:
        """Current simulation time (s)."""
        return self.start_time + self.n * self.step_size

    @property
    def system(self):
        return self.algorithm.system

    def value(self, ref) -> Any:
        return self.algorithm.value(ref)

    def initialize(self) -> None:
        self.algorithm.initialize(self.time)
        for m in self.manipulators:
            m.simulation_initialized(self)
        for o in self.observers:
            o.simulation_initialized(self)

    def step(self) -> bool:
        """One step; False when a manipulator ended the run (no step taken) or a slave asked to end it
        (the step taken and observed)."""
        if self.manipulators:
            for m in self.manipulators:
                m.step_commencing(self)
            if self.done():
                return False
        self.algorithm.do_step(self.start_time + self.n * self.step_size, self.step_size, self.n)
        self.n += 1
        for o in self.observers:
            o.step_complete(self)
        return self.algorithm.terminated is None

    @property
    def terminated(self) -> tuple[str, float] | None:
        """``(slave, time in s)`` when a slave asked to end the simulation, else None."""
        return self.algorithm.terminated

    def stop(self, reason: str) -> None:
        """Ask the run to end before its next step (``reason``: e.g. ``"SIGTERM"``); the first request counts.

        Only sets a flag, so that a signal handler may call it: the step in progress completes, is
        observed, and the run then ends through :meth:`close` as any other.  Every slave is told
        (:meth:`~astrobaby.cosim.slave.Slave.interrupt`): one whose call does not return may abandon it.
        """
        if self.stop_request is None:
            self.stop_request = reason
            for slave in self.system.slaves.values():
                slave.interrupt()

    def done(self) -> bool:
        for m in self.manipulators:
            if m.done(self):
                return True
        return False

    def run(self, steps: int) -> int:
        """Initialize, step up to ``steps`` times (fewer if a manipulator ends the run), close.

        Returns the step count reached (``first_step`` + the steps taken).  A :meth:`stop` request is
        honoured before each step (:attr:`interrupted` then holds it), and ends a step whose slave
        abandons a call after it (:class:`~astrobaby.cosim.errors.StepInterrupted`).  Errors propagate
        after :meth:`close`.

        What exists once the slaves are set up (their libraries, their loaded knowledge) lives as long
        as the run: it is kept out of the cyclic garbage collector's passes while the run steps and its
        slaves terminate (``gc.freeze``; given back at the end), which would otherwise walk it all again
        each time the collector looks at the oldest objects -- a tenth of a second each, with numba loaded.
        """
        error: BaseException | None = None
        frozen = False
        try:
            self.initialize()
            if gc.get_freeze_count() == 0:  # not inside someone else's freeze: theirs stays theirs
                gc.freeze()
                frozen = True
            while self.n < self.first_step + steps:
                if self.stop_request is not None:
                    self.interrupted = self.stop_request
                    break
                if not self.step():
                    break
        except StepInterrupted:  # a slave abandoned a call after the stop request: the step is not taken
            self.interrupted = self.stop_request
        except BaseException as exc:
            error = exc
            raise
        finally:
            try:
                self.close(error)  # the slaves' last writes (a learner's knowledge) still frozen out
            finally:
                if frozen:
                    gc.unfreeze()
        return self.n

    def close(self, error: BaseException | None = None) -> None:
        """Terminate every slave and end every observer, once."""
        if self._closed:
            return
        self._closed = True
        problems = []
        for m in self.manipulators:
            try:
                m.simulation_ending(self, error)
            except Exception as exc:  # it must not keep the slaves from being terminated
                problems.append(f"{type(m).__name__}: {exc}")
        for name, slave in self.system.slaves.items():
            try:
                slave.terminate()
            except Exception as exc:  # a broken slave must not hide the others
                problems.append(f"{name}: {exc}")
        for o in self.observers:
            o.simulation_ended(self, error)
        if problems and error is None:
            raise SlaveError("terminate failed: " + "; ".join(problems))
