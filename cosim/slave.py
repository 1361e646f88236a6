"""The Slave contract: the FMI co-simulation life cycle in Python words.

Everything the master steps is a :class:`Slave` -- an FMU, the Exudyn robot,
the learner, a schedule -- so the master has one code path.

Call order (enforced by the master, assumed by every slave)::

    slave = factory(name, parameters)   # validate configuration, declare variables
    slave.setup(start_time)             # build the model, apply start values
    loop:
        slave.set({input: value, ...})  # inputs for the coming step
        slave.step(t, dt)  -> StepStatus
        slave.get([output, ...])        # outputs at t + dt
        [slave.get_state() / slave.set_state(s)]   # rollback, episode reset
        [slave.reset(t)]                # back to the state right after setup, clock at t
    slave.terminate()                   # always, also after an error

Error rule (as libcosim's ``slave``): any method may raise; the slave is then
considered broken and the master only calls ``terminate()`` on it.  A slave
whose step cannot be completed with this ``dt`` but could with a smaller one
returns :data:`StepStatus.DISCARD` (``fmi2Discard``) instead of raising.  A
slave that asks to end the simulation (an FMU's ``fmi2Terminated`` or
``terminateSimulation``) returns :data:`StepStatus.TERMINATE`: a normal end, not
an error -- its outputs are read, the run ends after this step and every slave
is terminated.

Stopping: when the run is asked to stop (SIGINT, SIGTERM), the master calls
``interrupt()`` on every slave, maybe from a signal handler while one of its
calls is in progress; it may only take note.  A slave whose call can block for
long (an FMU in a child process that hangs) may then abandon that call by
raising :class:`~astrobaby.cosim.errors.StepInterrupted`: the run ends as
interrupted, not failed, and the master calls ``terminate()`` on every slave.

Values
------
A variable has a ``shape``: ``()`` for a scalar (a Python ``float``/``int``/
``bool``/``str``), ``(n,)`` for a vector (a NumPy array of that length).
``get`` returns values in the order of the names asked for; the master asks
with the same list every step, so a slave may cache per-list lookups.
Element ``k`` of a vector ``v`` is addressed ``v[k]`` by connections and
records; a slave only ever sees whole variable names.

Results folder and resuming
---------------------------
A component type that keeps files of its own (the learner's knowledge base)
registers with ``run_dir=True`` (:class:`~astrobaby.cosim.registry.TypeInfo`)
and is then made with two more parameters:

* ``run_dir`` -- the run's results folder (a path string), where it keeps its
  files; None when there is none (``validate``, a Gymnasium environment);
* ``resume`` -- the folder of an earlier run to continue from (``astrobaby run
  --resume DIR``; a path string), or None for a fresh start.

The component alone knows which of its files it needs: when it is made, it
takes them from ``resume`` into ``run_dir`` itself, and leaves them in place
when the two are the same folder (``--resume runs/x -o runs/x`` continues in
place and must not destroy them).  What it cannot resume from it reports as a
:class:`~astrobaby.cosim.errors.ParameterError` with path ``("resume",)``; the
scenario turns that into ``--resume DIR: <message>``.  The master never reads,
copies or names a component's files.

Continuing a run.  What a component needs besides its files to continue a run
exactly (its random generators' states) it gives as JSON-able data,
:meth:`Slave.run_state`, and takes back, after ``setup``, through
:meth:`Slave.continue_run`.  The master gathers these with its own state (the
step, the episodes) into one record at episode boundaries (the scenario's
``checkpoint_every``) and at the end, and
hands it to each component that keeps files (:meth:`Slave.keep_run_state`),
which keeps it with them in the same commit; a component made with ``resume``
gives back the record its files held (:meth:`Slave.kept_run_state`).  The
component does not look inside the record; the master does not know where it is
kept.
"""

from __future__ import annotations

import abc
import enum
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

__all__ = ["Causality", "StepStatus", "Variable", "Slave"]

Causality = Literal["parameter", "input", "output", "local"]
VarType = Literal["real", "integer", "boolean", "string"]


class StepStatus(enum.Enum):
    """Outcome of :meth:`Slave.step`: ``OK``; ``DISCARD``, not done, try a smaller step; ``TERMINATE``,
    done as far as the slave goes, and it asks to end the simulation here (see the module docstring)."""

    OK = "ok"
    DISCARD = "discard"
    TERMINATE = "terminate"


@dataclass(frozen=True)
class Variable:
    """One variable of a slave.

    Parameters
    ----------
    name : str
        Exact name, as used in connections and records (``"thrust"``).
    causality : {"parameter", "input", "output", "local"}
    shape : tuple of int
        ``()`` scalar, ``(n,)`` vector of length ``n``.
    type : {"real", "integer", "boolean", "string"}
    unit : str
        Physical unit, for documentation and records (``"m"``, ``"rad"``).
    description : str
    direct_feedthrough : bool
        For outputs: whether the output depends on inputs of the same step
        (the FMI ``ModelStructure/Outputs`` dependency); used to find
        algebraic loops.
    resettable : bool
        For outputs and locals: the variable has a start value that can be
        set, taking effect at the next ``setup`` or ``reset`` (an FMU's
        ``initial="exact"`` / ``"approx"``), so an episode reset may draw it.
    """

    name: str
    causality: Causality
    shape: tuple[int, ...] = ()
    type: VarType = "real"
    unit: str = ""
    description: str = ""
    direct_feedthrough: bool = False
    resettable: bool = False

    @property
    def size(self) -> int:
        """Number of scalar elements (1 for a scalar)."""
        n = 1
        for d in self.shape:
            n *= d
        return n


class Slave(abc.ABC):
    """A component the master can step.  See the module docstring for the life cycle."""

    #: Instance name within the system (``"robot"``).
    name: str

    @abc.abstractmethod
    def variables(self) -> Sequence[Variable]:
        """All variables, known right after construction (before ``setup``)."""

    @abc.abstractmethod
    def setup(self, start_time: float) -> None:
        """Instantiate and initialize the model at ``start_time`` (s)."""

    @abc.abstractmethod
    def set(self, values: Mapping[str, Any]) -> None:
        """Set inputs (or tunable parameters) by name, whole variables only."""

    @abc.abstractmethod
    def step(self, t: float, dt: float) -> StepStatus:
        """Advance from ``t`` to ``t + dt`` (s) with the inputs last set."""

    @abc.abstractmethod
    def get(self, names: Sequence[str]) -> list[Any]:
        """Values of the named variables, in the order asked for."""

    @property
    def can_get_state(self) -> bool:
        """Whether :meth:`get_state` / :meth:`set_state` are available."""
        return False

    def get_state(self) -> Any:
        """An opaque snapshot of the complete state (time included)."""
        raise NotImplementedError(f"{self.name}: this slave cannot save its state")

    def set_state(self, state: Any) -> None:
        """Restore a snapshot taken by :meth:`get_state`, exactly."""
        raise NotImplementedError(f"{self.name}: this slave cannot restore a state")

    def reset(self, start_time: float) -> None:
        """Return to the state right after :meth:`setup`, with the clock at ``start_time`` (s).

        Parameters set since (e.g. new start values) take effect.  Used for
        episode resets; the next step is ``step(start_time, dt)``.
        """
        raise NotImplementedError(f"{self.name}: this slave cannot reset")

    def run_state(self) -> Any:
        """JSON-able data this slave needs, besides its files, to continue the run exactly from here
        (between two steps: its random generators' states); None when it needs nothing."""
        return None

    def continue_run(self, state: Any) -> None:  # noqa: B027  (optional hook: most slaves draw nothing)
        """Take up ``state``, what :meth:`run_state` gave in the run being continued (after ``setup``,
        before anything else)."""

    def keep_run_state(self, record: Mapping[str, Any]) -> None:  # noqa: B027  (for types that keep files)
        """A type with ``run_dir``: keep the master's ``record`` (JSON-able) with this component's own
        files, committed with them at once, so that a run resumed from them continues from here."""

    def kept_run_state(self) -> Mapping[str, Any] | None:
        """A type with ``run_dir`` made with ``resume``: the record its files held (:meth:`keep_run_state`);
        None when they hold none."""
        return None

    def terminate(self) -> None:  # noqa: B027  (optional hook: most slaves have nothing to release)
        """Release resources.  Called exactly once, also after an error."""

    def interrupt(self) -> None:  # noqa: B027  (optional hook: most slaves' calls end soon anyway)
        """The run was asked to stop; maybe called from a signal handler (see the module docstring)."""

    def variable(self, name: str) -> Variable:
        """The :class:`Variable` called ``name``; ``KeyError`` if there is none."""
        for v in self.variables():
            if v.name == name:
                return v
        raise KeyError(name)
