"""The ``schedule`` component: a table of time -> values, played open loop.

Like the fmi-cross-check ``_in.csv`` input files: a strictly non-decreasing
time column and one column per signal; a repeated time marks an event (the
later row holds from that time on).  Between rows the value is held
(``interpolation: step``) or interpolated (``linear``); outside the table the
first / last row holds.

Scenario form::

    sched:
      type: schedule
      parameters:
        interpolation: step          # or linear
        time: [0.0, 1.0]
        signals:
          u: [[0, 0, 1.0], [0, 0, 0]]   # vector output u, shape (3,)
          k: [1.0, 2.0]                 # scalar output k
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from math import isfinite
from typing import Any, Literal

import numpy as np
import pydantic

from .errors import ParameterError
from .params import Params, validate
from .registry import register
from .slave import Slave, StepStatus, Variable

__all__ = ["Schedule", "ScheduleParams", "interpolate", "nonfinite_row"]


class ScheduleParams(Params):
    """Parameters of a schedule."""

    interpolation: Literal["step", "linear"] = "step"
    time: list[float] = pydantic.Field(min_length=1)
    signals: dict[str, list[float] | list[list[float]]] = pydantic.Field(min_length=1)

    @pydantic.model_validator(mode="after")
    def _check_table(self) -> ScheduleParams:
        t = np.asarray(self.time)
        if not np.all(np.isfinite(t)):
            raise ValueError("time: values must be finite")
        if np.any(np.diff(t) < 0):
            raise ValueError("time: must be non-decreasing")
        for name, rows in self.signals.items():
            if len(rows) != len(t):
                raise ValueError(f"signals.{name}: {len(rows)} rows for {len(t)} time points")
            arr = np.asarray(rows, dtype=float)
            if arr.ndim > 2 or not np.all(np.isfinite(arr)):
                raise ValueError(f"signals.{name}: rows must be equal-length lists of finite numbers")
        return self


def _finite(value: Any) -> bool:
    """False for a float NaN or inf, or a list holding one; True for anything else (checked later)."""
    if isinstance(value, float):
        return isfinite(value)
    if isinstance(value, (list, tuple)):
        return all(_finite(x) for x in value)
    return True


def nonfinite_row(time: Any, signals: Any) -> tuple[tuple, str] | None:
    """The first row of a table that holds NaN or inf, as ``(path, message)``; None when there is none.

    ``path`` is ``("time", i)`` or ``("signals", name, i)``; the message names the row by its index
    and time: ``"row 2 at t=1.5 s is not finite, got [0.0, nan]"``.  Anything else that is wrong
    with the table is left to :class:`ScheduleParams`.
    """
    times = time if isinstance(time, (list, tuple)) else []
    for i, t in enumerate(times):
        if not _finite(t):
            after = f" (after t={times[i - 1]:g} s)" if i and _is_number(times[i - 1]) else ""
            return ("time", i), f"row {i}{after}: the time is not finite, got {t!r}"
    for name, rows in signals.items() if isinstance(signals, Mapping) else ():
        for i, row in enumerate(rows if isinstance(rows, (list, tuple)) else []):
            if not _finite(row):
                at = f" at t={times[i]:g} s" if i < len(times) and _is_number(times[i]) else ""
                return ("signals", name, i), f"row {i}{at} is not finite, got {row!r}"
    return None


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def interpolate(t: float, time: np.ndarray, values: np.ndarray, linear: bool) -> np.ndarray:
    """Value of a table at ``t``.

    ``values`` has one row per entry of ``time``.  ``step``: the last row whose
    time is <= ``t`` (so at an event time the row after the event);
    ``linear``: interpolated between the rows around ``t``, the row after an
    event at the event time.  Held constant outside the table.
    """
    i = int(np.searchsorted(time, t, side="right")) - 1
    if i < 0:
        return values[0]
    if not linear or i >= len(time) - 1:
        return values[i]
    t0, t1 = time[i], time[i + 1]
    w = (t - t0) / (t1 - t0)
    return values[i] + w * (values[i + 1] - values[i])


class Schedule(Slave):
    """Outputs given as a table of time -> values (see the module docstring)."""

    def __init__(self, name: str, params: ScheduleParams):
        self.name = name
        self._time = np.asarray(params.time, dtype=float)
        self._linear = params.interpolation == "linear"
        self._tables = {k: np.asarray(v, dtype=float) for k, v in params.signals.items()}
        self._vars = [
            Variable(k, "output", tuple(v.shape[1:]), description="scheduled value") for k, v in self._tables.items()
        ]
        self._t = 0.0

    def variables(self) -> Sequence[Variable]:
        return self._vars

    def setup(self, start_time: float) -> None:
        self._t = float(start_time)

    def set(self, values: Mapping[str, Any]) -> None:
        if values:
            raise KeyError(f"{self.name}: a schedule has no inputs, got {sorted(values)}")

    def step(self, t: float, dt: float) -> StepStatus:
        self._t = t + dt
        return StepStatus.OK

    def get(self, names: Sequence[str]) -> list[Any]:
        out = []
        for n in names:
            v = interpolate(self._t, self._time, self._tables[n], self._linear)
            out.append(float(v) if v.ndim == 0 else v.copy())
        return out

    @property
    def can_get_state(self) -> bool:
        return True

    def get_state(self) -> float:
        return self._t

    def set_state(self, state: float) -> None:
        self._t = state

    def reset(self, start_time: float) -> None:
        self._t = float(start_time)


@register("schedule")
def schedule(name: str, parameters: Mapping[str, Any]) -> Schedule:
    """Factory of the ``schedule`` component type; a row with NaN or inf is named by its index and time."""
    table = parameters if isinstance(parameters, Mapping) else {}
    bad = nonfinite_row(table.get("time"), table.get("signals"))
    if bad is not None:
        raise ParameterError(bad[1], bad[0])
    return Schedule(name, validate(ScheduleParams, parameters))
