"""Co-simulation FMUs (FMI 2.0 / 3.0) as Slaves: :class:`FmuSlave`.

The FMU integrates itself; ``step(t, dt)`` is its ``doStep``, called through
the raw function bound once after initialization (no fmpy wrapper per step).
``fmi2Discard`` / ``fmi3Discard`` (or an FMI 3 early return before ``t + dt``)
become :data:`~astrobaby.cosim.slave.StepStatus.DISCARD`: the master may roll
back and retry with a smaller step.  An FMU that asks to end the simulation --
FMI 2: ``fmi2Discard`` and then ``fmi2GetBooleanStatus(fmi2Terminated)`` true;
FMI 3: ``terminateSimulation`` set by ``fmi3DoStep`` -- ends the run normally:
the step returns :data:`~astrobaby.cosim.slave.StepStatus.TERMINATE`, the
FMU's outputs are read as it left them and the run ends at the end of this step
(also when the FMU stopped inside it, at an earlier last successful time: the
master's clock has whole steps only).  An FMU failing is an
:class:`~astrobaby.cosim.errors.FmuError` naming the FMU and the time.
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
            if exc.status == 2:
                return StepStatus.TERMINATE if self._terminated() else StepStatus.DISCARD
            raise FmuError(
                f"{self.where}: doStep at t={t:.6g} failed with status {exc.status}{self._last_message()}"
            ) from exc
        if self._term.value:
            return StepStatus.TERMINATE
        if self._early.value and self._last.value < t + dt:
            return StepStatus.DISCARD
        return StepStatus.OK

    def _terminated(self) -> bool:
        """After a discard: does the FMU ask to end the simulation (FMI 2 ``fmi2Terminated``)?"""
        if self.opened.version == 3:
            return bool(self._term.value)
        flag = ctypes.c_int(0)
        status = self._fmu._functions["fmi2GetBooleanStatus"](self._fmu.component, _FMI2_TERMINATED, ctypes.byref(flag))
        return status <= 1 and bool(flag.value)
