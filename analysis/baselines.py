"""Baseline attitude controllers built with python-control from the linearised plant.

Two component types (Slaves), registered through the ``astrobaby.components``
entry point ``baselines = "analysis.baselines"``:

* ``time-optimal-baseline``: the time-optimal bang-bang law of the double
  integrator ``e'' = -alpha u``: ``u = bound sign(sigma)`` with the switching
  curve ``sigma = e + de/dt |de/dt| / (2 alpha) = 0``, linear inside a thin
  boundary layer ``|sigma| < band`` (a sampled relay would otherwise chatter);
* ``lqr-baseline``: the discrete LQR gain (:func:`control.dlqr`) of the same
  double integrator discretised at the control step with a zero-order hold
  (:func:`control.c2d`), Bryson weights, its command clipped to the bound.

Both drive one couple per attitude axis and the main engine, "turn then
thrust": full main thrust while every angle error is within ``align``.

Variables: inputs ``error`` (n, rad: the beacon's angle about each controlled
axis, which a positive command reduces -- ``robot.angles`` yaw, pitch) and
``angular_velocity`` (n, rad/s: the body's rate about the same axes, so that
``de/dt = -angular_velocity`` for a beacon far away); outputs ``torque`` (n
commands) and ``main`` (the main engine's command).  Analysis may know what
channels mean; the learner (controller/) may not.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Annotated, Any

import control
import numpy as np
import pydantic
from pydantic import Field

from astrobaby.cosim.params import Params, validate
from astrobaby.cosim.registry import register
from astrobaby.cosim.slave import Slave, StepStatus, Variable

from .attitude import double_integrator

__all__ = ["BaselineParams", "Baseline", "time_optimal_law", "lqr_gain", "time_optimal_baseline", "lqr_baseline"]

Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]


class BaselineParams(Params):
    """Parameters of a baseline.

    Attributes
    ----------
    alpha_max : list of float
        Per axis, rad/s^2 at full command.
    bound : list of float
        Per axis, the command's magnitude limit.
    step : float
        The control step, s (the LQR is designed for it).
    align : float
        Main engine on while every |error| < align, rad.  Default 0.2.
    band : float, optional
        Boundary layer of the time-optimal law, rad; default ``alpha h^2`` (the
        angle one full step of acceleration makes in one step).
    error_scale, rate_scale : float
        Bryson weights of the LQR: Q = diag(1/error_scale^2, 1/rate_scale^2), R = 1/bound^2.
    """

    alpha_max: Annotated[list[Positive], Field(min_length=1)]
    bound: Annotated[list[Positive], Field(min_length=1)]
    step: Positive
    align: Positive = 0.2
    band: Positive | None = None
    error_scale: Positive = 0.3
    rate_scale: Positive = 0.3

    @pydantic.model_validator(mode="after")
    def _same_length(self) -> BaselineParams:
        if len(self.bound) != len(self.alpha_max):
            raise ValueError(f"bound: {len(self.bound)} values for {len(self.alpha_max)} axes")
        return self


def time_optimal_law(
    e: np.ndarray, rate: np.ndarray, alpha: np.ndarray, bound: np.ndarray, band: np.ndarray
) -> np.ndarray:
    """``bound sat(sigma / band)``, ``sigma = e + rate |rate| / (2 alpha)`` (the switching curve)."""
    sigma = e + rate * np.abs(rate) / (2 * alpha)
    return bound * np.clip(sigma / band, -1.0, 1.0)


def lqr_gain(alpha: float, bound: float, step: float, error_scale: float, rate_scale: float) -> np.ndarray:
    """The discrete LQR gain K (1 x 2) of ``e'' = -alpha u`` at ``step`` (u = -K [e, de/dt])."""
    plant = control.c2d(double_integrator(alpha), step, "zoh")
    Q = np.diag([1 / error_scale**2, 1 / rate_scale**2])
    K, _, _ = control.dlqr(plant, Q, np.array([[1 / bound**2]]))
    return np.asarray(K)


class Baseline(Slave):
    """A baseline controller (see the module docstring); ``law`` is "time-optimal" or "lqr"."""

    def __init__(self, name: str, params: BaselineParams, law: str):
        self.name, self.p, self.law = name, params, law
        n = len(params.alpha_max)
        self.alpha = np.array(params.alpha_max)
        self.bound = np.array(params.bound)
        self.band = self.alpha * params.step**2 if params.band is None else np.full(n, params.band)
        if law == "lqr":
            self.K = np.vstack(
                [
                    lqr_gain(a, b, params.step, params.error_scale, params.rate_scale)
                    for a, b in zip(self.alpha, self.bound)
                ]
            )
        self._vars = [
            Variable("error", "input", (n,), unit="rad", description="angle error per axis"),
            Variable("angular_velocity", "input", (n,), unit="rad/s", description="body rate per axis"),
            Variable("torque", "output", (n,), description="couple command per axis"),
            Variable("main", "output", (), description="main engine command"),
        ]
        self._n = n

    def variables(self) -> Sequence[Variable]:
        return self._vars

    def setup(self, start_time: float) -> None:
        self.e = np.zeros(self._n)
        self.w = np.zeros(self._n)
        self.torque = np.zeros(self._n)
        self.main = 0.0

    def set(self, values: Mapping[str, Any]) -> None:
        for k, v in values.items():
            if k == "error":
                self.e = np.asarray(v, dtype=float).reshape(self._n)
            elif k == "angular_velocity":
                self.w = np.asarray(v, dtype=float).reshape(self._n)
            else:
                raise KeyError(f"{self.name}: no input called {k!r}")

    def step(self, t: float, dt: float) -> StepStatus:
        rate = -self.w
        if self.law == "lqr":
            u = -np.einsum("ij,ij->i", self.K, np.column_stack([self.e, rate]))
            self.torque = np.clip(u, -self.bound, self.bound)
        else:
            self.torque = time_optimal_law(self.e, rate, self.alpha, self.bound, self.band)
        self.main = 1.0 if np.all(np.abs(self.e) < self.p.align) else 0.0
        return StepStatus.OK

    def get(self, names: Sequence[str]) -> list[Any]:
        out = []
        for n in names:
            if n == "torque":
                out.append(self.torque.copy())
            elif n == "main":
                out.append(self.main)
            elif n == "error":
                out.append(self.e.copy())
            elif n == "angular_velocity":
                out.append(self.w.copy())
            else:
                raise KeyError(f"{self.name}: no variable {n!r}")
        return out

    @property
    def can_get_state(self) -> bool:
        return True

    def get_state(self):
        return (self.e.copy(), self.w.copy(), self.torque.copy(), self.main)

    def set_state(self, state) -> None:
        e, w, torque, main = state
        self.e, self.w, self.torque, self.main = e.copy(), w.copy(), torque.copy(), main

    def reset(self, start_time: float) -> None:
        self.setup(start_time)


@register("time-optimal-baseline")
def time_optimal_baseline(name: str, parameters: Mapping[str, Any]) -> Baseline:
    """Factory of the ``time-optimal-baseline`` component type."""
    return Baseline(name, validate(BaselineParams, parameters), "time-optimal")


@register("lqr-baseline")
def lqr_baseline(name: str, parameters: Mapping[str, Any]) -> Baseline:
    """Factory of the ``lqr-baseline`` component type."""
    return Baseline(name, validate(BaselineParams, parameters), "lqr")
