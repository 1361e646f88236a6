"""The project's error hierarchy.

Every error a user can cause is an :class:`AstrobabyError` and also a built-in
exception, so callers may catch either.  Messages say who, what and where, e.g.
``scenarios/beacon.yaml:14: components.robot.parameters.mass: must be > 0, got -3``.
The CLI prints ``str(error)`` on one line and exits with code 2.
"""

from __future__ import annotations

__all__ = [
    "AstrobabyError",
    "ScenarioError",
    "ParameterError",
    "ConnectionSpecError",
    "SlaveError",
    "StepError",
    "FmuError",
    "StepInterrupted",
]


class AstrobabyError(Exception):
    """Base of every error a user can cause (bad input, a failing slave)."""


class ScenarioError(AstrobabyError, ValueError):
    """A scenario file that cannot be read or does not validate."""


class ParameterError(AstrobabyError, ValueError):
    """A component parameter that does not validate.

    ``path`` is the dotted path of the offending field inside the component's
    parameters (e.g. ``("thrusters", 2, "max")``); the scenario layer prefixes
    it with the file, the line and the component.
    """

    def __init__(self, message: str, path: tuple = ()):
        super().__init__(message)
        self.message = message
        self.path = tuple(path)


class ConnectionSpecError(AstrobabyError, ValueError):
    """A connection between variables that cannot be established (or a component name taken twice).

    The message names both variables: ``Cannot connect robot.thrust <- sched.u: shapes (4,) and (3,) differ``.
    """


class SlaveError(AstrobabyError, RuntimeError):
    """A slave that failed (an exception in a call, a NaN in an output)."""


class FmuError(SlaveError):
    """An FMU that cannot be loaded, instantiated or run; names the FMU and the cause."""


class StepError(SlaveError):
    """One or more slaves failed to complete a step; names each of them."""


class StepInterrupted(BaseException):
    """A slave's call abandoned because the run was asked to stop (:meth:`~astrobaby.cosim.slave.Slave.interrupt`).

    Not an error: the execution ends the run as interrupted.  A ``BaseException``, as
    ``KeyboardInterrupt``, so that the algorithm, which collects the exceptions of every
    slave of a step into one :class:`StepError`, lets it through at once.
    """
