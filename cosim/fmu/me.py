"""Model-exchange FMUs (FMI 2.0 / 3.0) as Slaves, integrated with CVode.

:class:`MeFmuSlave` is the sibling of :class:`~astrobaby.cosim.fmu.cs.FmuSlave` over
:class:`~astrobaby.cosim.fmu.base.FmuBase` -- the same variables, start values,
structural parameters, value plans, logging, FMU state and error messages --
whose life cycle is FMI model exchange, following fmpy's ``simulateME``:

- ``setup``: instantiate (``FMU2Model`` / ``FMU3Model``), start values,
  initialization, the initial event iteration, continuous-time mode and a
  CVode solver (``fmpy.sundials.CVodeSolver``; relative tolerance from the
  ``tolerance`` parameter, else the FMU's ``DefaultExperiment``, else 1e-6).
- ``step(t, dt)``: CVode from ``t`` to ``t + dt`` (never beyond: a stop time
  is set; the largest internal step is ``dt / 2``), with the inputs set by
  the master held over the step.  Time events (``nextEventTime`` in the
  step), state events (roots of the event indicators) and step events
  (``completedIntegratorStep``) run an event iteration and re-initialize the
  solver.  A changed input re-initializes it too, since a held input jumps
  at the step boundary.  Discrete inputs and parameters are set in event mode.
- The FMU asking to end the simulation -- ``terminateSimulation`` from
  ``completedIntegratorStep`` or from the event iteration (FMI 2
  ``fmi2NewDiscreteStates``, FMI 3 ``fmi3UpdateDiscreteStates``) -- is a
  normal end: integration stops at that time, the FMU's outputs are read as it
  left them, and the step returns
  :data:`~astrobaby.cosim.slave.StepStatus.TERMINATE` (the run ends at the end
  of this step: the master's clock has whole steps only).  Asked for in the
  initial event iteration, before any step, it is an error.
- A failing FMI call or CVode is an :class:`~astrobaby.cosim.errors.FmuError`
  naming the FMU and the time.

Scenario form: as ``type: fmu``; an FMU with only model exchange is run this
way, one that has both needs ``interface: me``.
"""

from __future__ import annotations

import ctypes
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model
from fmpy.fmi3 import FMU3Model
from fmpy.sundials import CVodeSolver
from fmpy.sundials.cvode import CVodeSetMaxStep
from fmpy.sundials.libraries import sundials_cvode
from fmpy.sundials.sundials_types import sunrealtype

from ..errors import FmuError
from ..fmi import OpenedFmu
from ..slave import StepStatus
from .base import FmuBase, FmuState
from .params import FmuParams

__all__ = ["MeFmuSlave"]

#: default relative tolerance of CVode when neither the scenario nor the FMU gives one
DEFAULT_TOLERANCE = 1e-6
#: largest internal CVode step, as a fraction of the communication step
MAX_STEP_FRACTION = 0.5
#: event iterations before giving up
MAX_EVENT_ITERATIONS = 1000


class _HeldInputs:
    """The solver's ``input``: the master's inputs are already set and held over the step."""

    def apply(self, *args, **kwargs) -> None:
        pass


@dataclass(frozen=True)
class _MeState:
    """FMU state plus what the slave knows beside it (clock, next time event, held inputs)."""

    fmu: FmuState
    time: float
    next_event: float | None
    held: dict


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(a, b)
    return a == b


class MeFmuSlave(FmuBase):
    """A model-exchange FMU as a Slave.  See the module docstring."""

    interface = "me"

    def __init__(self, name: str, params: FmuParams, opened: OpenedFmu | None = None):
        super().__init__(name, params, opened)
        md = self.opened.md
        self._continuous = {
            n for n, v in self._md_vars.items() if v.causality == "input" and v.variability == "continuous"
        }
        ex = md.defaultExperiment
        #: CVode's relative tolerance (the absolute one is it times each state's nominal value)
        self.rtol = (
            params.tolerance
            if params.tolerance is not None
            else (float(ex.tolerance) if ex is not None and ex.tolerance else DEFAULT_TOLERANCE)
        )
        self._solver = None
        self._in_ct = False  # in continuous-time mode
        self._time = 0.0
        self._next_event: float | None = None
        self._held: dict[str, Any] = {}
        self._restart = False  # re-initialize the solver before the next step
        self._dt = None
        self._error: Exception | None = None  # raised inside a solver callback
        self._terminated: float | None = None  # when the FMU asked to end the simulation

    # -- life cycle -------------------------------------------------------------

    def _fmu_class(self) -> type:
        return FMU2Model if self.opened.version == 2 else FMU3Model

    def _interface(self) -> Any:
        return self.opened.md.modelExchange

    def _initialize(self, start_time: float) -> None:
        """FmuBase's initialization, which ends in :meth:`_enter_step_mode`."""
        self._solver, self._in_ct = None, False
        super()._initialize(start_time)

    def _enter_step_mode(self, start_time: float) -> None:
        """The initial event iteration (the FMU is in event mode), continuous-time mode, a new solver."""
        fmu = self._fmu
        try:
            self._terminated = None
            self._update_discrete(start_time)
            if self._terminated is not None:
                raise FmuError(
                    f"{self.where}: the FMU asked to terminate at t={start_time:.6g}, in its initialization"
                    f"{self._last_message()}"
                )
            fmu.enterContinuousTimeMode()
            self._in_ct = True
            self._solver = self._new_solver(start_time)
            self._check_callbacks(f"creating the solver at t={start_time:.6g}")
        except FMICallException as exc:
            raise FmuError(f"{self.where}: initialization failed: {exc}{self._last_message()}") from exc
        self._time, self._held, self._restart, self._dt = start_time, {}, False, None

    def _new_solver(self, start_time: float) -> CVodeSolver:
        fmu, v2 = self._fmu, self.opened.version == 2
        if v2:
            nx, nz = self.opened.md.numberOfContinuousStates, self.opened.md.numberOfEventIndicators
        else:
            nx, nz = fmu.getNumberOfContinuousStates(), fmu.getNumberOfEventIndicators()
        g = self._guard
        return CVodeSolver(
            nx=nx,
            nz=nz,
            get_x=g(fmu.getContinuousStates),
            set_x=g(fmu.setContinuousStates),
            get_dx=g(fmu.getDerivatives if v2 else fmu.getContinuousStateDerivatives),
            get_z=g(fmu.getEventIndicators),
            get_nominals=g(fmu.getNominalsOfContinuousStates),
            set_time=g(fmu.setTime),
            input=_HeldInputs(),
            startTime=start_time,
            relativeTolerance=self.rtol,
        )

    def _guard(self, fn):
        """``fn`` for a solver callback: an exception there would be lost in ctypes, so keep it."""

        def call(*args):
            try:
                return fn(*args)
            except Exception as exc:
                if self._error is None:
                    self._error = exc
                return None

        return call

    def _check_callbacks(self, what: str) -> None:
        if self._error is not None:
            exc, self._error = self._error, None
            raise FmuError(f"{self.where}: {what} failed: {exc}{self._last_message()}") from exc

    def terminate(self) -> None:
        try:
            self._solver, self._in_ct = None, False  # CVodeFree in its __del__
        finally:
            super().terminate()

    # -- events -------------------------------------------------------------------

    def _update_discrete(self, t: float) -> None:
        """Event iteration (the FMU is in event mode); remembers the next time event, or that the FMU
        asked to end the simulation (it then stays in event mode)."""
        update = self._fmu.newDiscreteStates if self.opened.version == 2 else self._fmu.updateDiscreteStates
        for _ in range(MAX_EVENT_ITERATIONS):
            need, terminate, _, _, defined, next_time = update()
            if terminate:
                self._terminated = t
                return
            if not need:
                self._next_event = next_time if defined and next_time > t else None
                return
        raise FmuError(
            f"{self.where}: event iteration at t={t:.6g} did not converge in {MAX_EVENT_ITERATIONS} iterations"
        )

    def _event(self, t: float) -> None:
        fmu = self._fmu
        fmu.enterEventMode()
        self._in_ct = False
        self._update_discrete(t)
        if self._terminated is not None:
            return
        fmu.enterContinuousTimeMode()
        self._in_ct = True
        self._solver.reset(t)

    # -- Slave --------------------------------------------------------------------

    def set(self, values: Mapping[str, Any]) -> None:
        if not self._in_ct or all(k in self._continuous for k in values):
            super().set(values)
            for k, v in values.items():
                if k not in self._held or not _same(self._held[k], v):
                    self._held[k] = v.copy() if isinstance(v, np.ndarray) else v
                    self._restart = True
            return
        try:  # discrete inputs and parameters change in event mode
            self._fmu.enterEventMode()
            self._in_ct = False
            super().set(values)
            self._update_discrete(self._time)
            self._fmu.enterContinuousTimeMode()
            self._in_ct = True
        except FMICallException as exc:
            raise FmuError(
                f"{self.where}: setting {', '.join(values)} at t={self._time:.6g} failed: {exc}{self._last_message()}"
            ) from exc
        self._held.update({k: v.copy() if isinstance(v, np.ndarray) else v for k, v in values.items()})
        self._restart = True

    def step(self, t: float, dt: float) -> StepStatus:
        solver, fmu, end = self._solver, self._fmu, t + dt
        eps = 1e-12 * max(1.0, abs(end))
        if self._terminated is not None:
            raise FmuError(f"{self.where}: the FMU asked to terminate at t={self._terminated:.6g}; no more steps")
        try:
            if self._restart or abs(t - self._time) > eps:
                fmu.setTime(t)
                solver.reset(t)
                self._time, self._restart = t, False
            if dt != self._dt:
                CVodeSetMaxStep(solver.cvode_mem, dt * MAX_STEP_FRACTION)
                self._dt = dt
            while end - self._time > eps:
                ne = self._next_event
                time_event = ne is not None and ne <= end + eps
                target = max(self._time, min(end, ne)) if time_event else end
                if target - self._time > eps:
                    self._integrate(target)  # may stop early at a state event
                if time_event and target - self._time <= eps and self._terminated is None:
                    self._time = target
                    self._event(target)
                if self._terminated is not None:
                    return StepStatus.TERMINATE  # outputs as the FMU left them, at self._time
        except FMICallException as exc:
            raise FmuError(
                f"{self.where}: step at t={self._time:.6g} failed with status {exc.status}{self._last_message()}"
            ) from exc
        self._time = end
        return StepStatus.OK

    def _integrate(self, target: float) -> None:
        """One CVode call towards ``target``; stops early at a state event, then runs the event."""
        solver, fmu = self._solver, self._fmu
        flag = _CVodeSetStopTime(solver.cvode_mem, target)  # never integrate past the step
        if flag < 0:
            raise FmuError(f"{self.where}: CVodeSetStopTime({target:.6g}) failed with flag {flag}")
        try:
            _, roots, t = solver.step(self._time, target)
        except Exception as exc:
            cause, self._error = self._error or exc, None
            raise FmuError(
                f"{self.where}: CVode failed between t={self._time:.6g} and {target:.6g}: {cause}{self._last_message()}"
            ) from cause
        self._check_callbacks(f"integrating from t={self._time:.6g} to {target:.6g}")
        if abs(t - target) <= 1e-12 * max(1.0, abs(target)):
            t = target
        fmu.setTime(t)
        self._time = t
        step_event = False
        if getattr(self.opened.md.modelExchange, "needsCompletedIntegratorStep", True):
            step_event, terminate = fmu.completedIntegratorStep(not self.can_get_state)  # rollback possible
            if terminate:
                self._terminated = t
                return
        if step_event or np.any(roots):
            self._event(t)

    # -- state --------------------------------------------------------------------

    def get_state(self) -> _MeState:
        state = _MeState(
            super().get_state(),
            self._time,
            self._next_event,
            {k: v.copy() if isinstance(v, np.ndarray) else v for k, v in self._held.items()},
        )
        self._restart = True  # continue from here exactly as after set_state
        return state

    def set_state(self, state: _MeState) -> None:
        super().set_state(state.fmu)
        self._time, self._next_event = state.time, state.next_event
        self._held = {k: v.copy() if isinstance(v, np.ndarray) else v for k, v in state.held.items()}
        self._restart = True


_CVodeSetStopTime = sundials_cvode.CVodeSetStopTime  # not wrapped by fmpy
_CVodeSetStopTime.argtypes, _CVodeSetStopTime.restype = [ctypes.c_void_p, sunrealtype], ctypes.c_int
