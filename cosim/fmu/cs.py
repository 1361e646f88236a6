"""Co-simulation FMUs (FMI 2.0 / 3.0) as Slaves: :class:`FmuSlave`.

The FMU integrates itself; ``step(t, dt)`` is its ``doStep``, called through
the raw function bound once after initialization (no fmpy wrapper per step).
``fmi2Discard`` / ``fmi3Discard`` (or an FMI 3 early return before ``t + dt``)
become :data:`~astrobaby.cosim.slave.StepStatus.DISCARD`: the master may roll
back and retry with a smaller step.  An FMU asking to terminate, or failing,
is an :class:`~astrobaby.cosim.errors.FmuError` naming the FMU and the time.
"""

from __future__ import annotations

import ctypes
from typing import Any

from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

from ..errors import FmuError
from ..fmi import check
from ..slave import StepStatus
from .base import FmuBase

__all__ = ["FmuSlave"]

_FMI2_TERMINATED = 3  # fmi2StatusKind fmi2Terminated


class FmuSlave(FmuBase):
    """A co-simulation FMU as a Slave.  See the module docstring."""

    interface = "cs"

    def _fmu_class(self) -> type:
        return FMU2Slave if self.opened.version == 2 else FMU3Slave

    def _interface(self) -> Any:
        return self.opened.md.coSimulation

    def _enter_step_mode(self, start_time: float) -> None:
        """Bind the raw ``doStep`` (and FMI 3's output flags) once for this instance."""
        fmu = self._fmu
        raw, comp = fmu._functions, fmu.component
        if self.opened.version == 2:
            do_step = raw["fmi2DoStep"]
            self._do_step = lambda t, dt: do_step(comp, t, dt, 0)
        else:
            self._ev, self._term, self._early, self._last = (
                ctypes.c_bool(),
                ctypes.c_bool(),
                ctypes.c_bool(),
                ctypes.c_double(),
            )
            do_step, refs = (
                raw["fmi3DoStep"],
                [ctypes.byref(x) for x in (self._ev, self._term, self._early, self._last)],
            )
            self._do_step = lambda t, dt: do_step(comp, t, dt, False, *refs)

    def step(self, t: float, dt: float) -> StepStatus:
        try:
            status = self._do_step(t, dt)
            if status > 1:
                check(status, "fmi2DoStep" if self.opened.version == 2 else "fmi3DoStep")
            if self.opened.version == 2:
                return StepStatus.OK
        except FMICallException as exc:
            if exc.status == 2 and not self._terminated():
                return StepStatus.DISCARD
            raise FmuError(
                f"{self.where}: doStep at t={t:.6g} failed with status {exc.status}{self._last_message()}"
            ) from exc
        if self._term.value:
            raise FmuError(f"{self.where}: the FMU asked to terminate at t={t:.6g}{self._last_message()}")
        if self._early.value and self._last.value < t + dt:
            return StepStatus.DISCARD
        return StepStatus.OK

    def _terminated(self) -> bool:
        """After a discard: did an FMI 2 FMU also terminate (``fmi2Terminated``)?"""
        if self.opened.version == 3:
            return False
        flag = ctypes.c_int(0)
        try:
            self._fmu.fmi2GetBooleanStatus(self._fmu.component, _FMI2_TERMINATED, ctypes.byref(flag))
        except FMICallException:
            return False
        return bool(flag.value)
