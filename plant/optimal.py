"""The time-optimal lower bound of an episode: turn, then thrust, rest to rest.

For a start at rest with the beacon at distance ``d`` and ``theta`` off the
nose, the fastest "turn then thrust" manoeuvre is two bang-bang double
integrators in sequence: a rest-to-rest turn through ``theta`` at the largest
angular acceleration ``alpha_max`` about the turning axis takes
``2 sqrt(theta / alpha_max)``; a rest-to-rest translation over ``d`` at the
largest forward acceleration ``a_max`` takes ``2 sqrt(d / a_max)``:

    t_optimal = 2 sqrt(theta / alpha_max) + 2 sqrt(d / a_max)

It is a bound for the learning curve (steps used / ``t_optimal`` in steps),
computed from the plant's own limits; the learner never sees it.
"""

from __future__ import annotations

import math

import numpy as np

from .thrusters import ThrusterLayout

__all__ = ["axis_limits", "t_optimal", "turn_acceleration"]


def axis_limits(layout: ThrusterLayout) -> tuple[np.ndarray, float]:
    """Largest torque about each body axis (N m) and largest force along the nose +x (N)."""
    reach = np.maximum(np.abs(layout.lo), np.abs(layout.hi))
    torque = np.abs(layout.B_T) @ reach
    forward = float(np.sum(np.maximum(layout.B_F[0] * layout.hi, layout.B_F[0] * layout.lo).clip(min=0.0)))
    return torque, forward


def turn_acceleration(direction: np.ndarray, torque: np.ndarray, inertia: np.ndarray) -> float:
    """Largest angular acceleration (rad/s^2) turning the nose +x towards ``direction`` (body frame).

    The axis is ``n = x × d``; the acceleration ``alpha n`` needs torque
    ``J alpha n`` (principal moments), each component within its limit.
    """
    d = np.asarray(direction, dtype=float)
    n = np.array([0.0, -d[2], d[1]])
    norm = np.linalg.norm(n)
    J = np.diag(inertia) if np.ndim(inertia) == 2 else np.asarray(inertia, dtype=float)
    if norm < 1e-12:  # already aligned (or exactly behind: any perpendicular axis)
        n = np.array([0.0, 0.0, 1.0]) if d[0] > 0 else np.array([0.0, 1.0, 0.0])
    else:
        n = n / norm
    need = np.abs(J * n)
    with np.errstate(divide="ignore"):
        limits = np.where(need > 1e-15, torque / np.where(need > 1e-15, need, 1.0), np.inf)
    return float(np.min(limits))


def t_optimal(theta: float, distance: float, alpha_max: float, a_max: float) -> float:
    """``2 sqrt(theta / alpha_max) + 2 sqrt(distance / a_max)`` (s); inf if a limit is zero."""
    if a_max <= 0 or (theta > 0 and alpha_max <= 0):
        return math.inf
    turn = 2.0 * math.sqrt(theta / alpha_max) if theta > 0 else 0.0
    return turn + 2.0 * math.sqrt(max(distance, 0.0) / a_max)
