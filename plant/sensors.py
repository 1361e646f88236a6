"""Sensors: beacon geometry in body axes, Gaussian noise and dropout.

Geometry
--------
With ``d`` the unit vector from the robot to a target expressed in body axes
(``d = R^T (target - x) / |target - x|``, ``R = exp([rotvec]x)`` body -> world)::

    yaw      = atan2(d_y, d_x)
    pitch    = atan2(-d_z, hypot(d_x, d_y))
    off_axis = arccos(d_x)

so that ``d = Rz(yaw) Ry(pitch) e_x`` (the ZY Euler angles of the target
direction in body axes): a positive torque about body z reduces a positive yaw,
one about body y a positive pitch, and ``off_axis`` is the angle between the
nose (+x) and the target.  At zero distance the direction is taken as ``e_x``.

With the ``planes`` convention the pitch is measured in the body's x-z plane as
the yaw is in its x-y plane, ``pitch = atan2(-d_z, d_x)``: the angle between the
nose and the target's projection on each plane.  Near the nose the two
conventions agree; behind the robot the Euler pitch is near 0 (the yaw alone
says "behind"), the plane pitch near ±π -- so that each angle alone is small
only when the target is ahead.

Noise and dropout ("low visibility")
------------------------------------
The sensor vector is a concatenation of *groups* (distance, angles, rates, ...).
Each group has a Gaussian noise ``sigma`` (in the group's unit) and a dropout
probability; on a dropout the group repeats its last reading (never NaN).  The
random numbers come from a ``numpy.random.Generator`` that the caller owns.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["direction_angles", "to_body", "target_reading", "SensorGroup", "SensorSuite"]


def direction_angles(dx: float, dy: float, dz: float, planes: bool = False) -> tuple[float, float, float]:
    """Yaw, pitch and off-axis angle (rad) of the unit vector ``d`` in body axes
    (``planes``: the pitch in the body's x-z plane)."""
    yaw = math.atan2(dy, dx)
    pitch = math.atan2(-dz, dx if planes else math.hypot(dx, dy))
    off_axis = math.acos(max(-1.0, min(1.0, dx)))
    return yaw, pitch, off_axis


def to_body(rotvec: Sequence[float], w: Sequence[float]) -> tuple[float, float, float]:
    """``R^T w``: a world vector in body axes, ``R = exp([rotvec]x)`` body -> world.

    Pure Python on three floats (faster than NumPy at this size): with
    ``t = |rotvec|``, ``R^T w = w - (sin t / t) (rotvec x w)
    + ((1 - cos t) / t^2) rotvec x (rotvec x w)`` (series for small ``t``).

    Parameters
    ----------
    rotvec : sequence of 3 float
        Rotation vector body -> world, rad.
    w : sequence of 3 float
        World-frame vector (any unit).
    """
    px, py, pz = rotvec
    wx, wy, wz = w
    t2 = px * px + py * py + pz * pz
    if t2 < 1e-8:
        a, b = 1.0 - t2 / 6.0, 0.5 - t2 / 24.0
    else:
        t = math.sqrt(t2)
        a, b = math.sin(t) / t, (1.0 - math.cos(t)) / t2
    cx, cy, cz = py * wz - pz * wy, pz * wx - px * wz, px * wy - py * wx  # rotvec x w
    ex, ey, ez = py * cz - pz * cy, pz * cx - px * cz, px * cy - py * cx  # rotvec x (rotvec x w)
    return wx - a * cx + b * ex, wy - a * cy + b * ey, wz - a * cz + b * ez


def target_reading(
    rotvec: Sequence[float], x: Sequence[float], target: Sequence[float], planes: bool = False
) -> tuple[float, float, float, float]:
    """Distance (m) and yaw, pitch, off-axis angle (rad) of ``target`` seen from the body.

    The same computation as ``direction_angles(*to_body(rotvec, target - x) / dist, planes)``,
    written out in one function because it runs every control step.

    Parameters
    ----------
    rotvec : sequence of 3 float
        Rotation vector body -> world, rad.
    x : sequence of 3 float
        Robot position, m, world frame.
    target : sequence of 3 float
        Target position, m, world frame.
    """
    px, py, pz = rotvec
    wx, wy, wz = target[0] - x[0], target[1] - x[1], target[2] - x[2]
    t2 = px * px + py * py + pz * pz
    if t2 < 1e-8:
        a, b = 1.0 - t2 / 6.0, 0.5 - t2 / 24.0
    else:
        t = math.sqrt(t2)
        a, b = math.sin(t) / t, (1.0 - math.cos(t)) / t2
    cx, cy, cz = py * wz - pz * wy, pz * wx - px * wz, px * wy - py * wx
    dx = wx - a * cx + b * (py * cz - pz * cy)
    dy = wy - a * cy + b * (pz * cx - px * cz)
    dz = wz - a * cz + b * (px * cy - py * cx)
    dist = math.sqrt(dx * dx + dy * dy + dz * dz)
    if dist < 1e-12:
        return dist, 0.0, 0.0, 0.0
    c = dx / dist
    return (
        dist,
        math.atan2(dy, dx),
        math.atan2(-dz, dx if planes else math.hypot(dx, dy)),
        math.acos(1.0 if c > 1.0 else (-1.0 if c < -1.0 else c)),
    )


@dataclass(frozen=True)
class SensorGroup:
    """A block of sensor channels sharing a unit, a noise level and a dropout.

    Parameters
    ----------
    name : str
    size : int
        Number of channels.
    unit : str
    noise : float
        Standard deviation of the additive Gaussian noise, in ``unit``.
    dropout : float
        Probability per reading that the whole group repeats its last value.
    """

    name: str
    size: int
    unit: str
    noise: float = 0.0
    dropout: float = 0.0


class SensorSuite:
    """Noise and dropout over a sensor vector made of :class:`SensorGroup` blocks.

    Random numbers drawn per :meth:`read`: ``len(self)`` standard normals if any
    group is noisy, then one uniform per group if any group can drop out --
    always the same count, so a seed gives one sequence.

    Parameters
    ----------
    groups : sequence of SensorGroup
    """

    def __init__(self, groups: Sequence[SensorGroup]):
        self.groups = tuple(groups)
        sizes = [g.size for g in self.groups]
        self.offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        self.size = int(self.offsets[-1])
        self.sigma = np.repeat([g.noise for g in self.groups], sizes).astype(float)
        self.dropout = np.array([g.dropout for g in self.groups], dtype=float)
        self.noisy = bool(np.any(self.sigma > 0.0))
        self.can_drop = bool(np.any(self.dropout > 0.0))
        self._slices = [slice(int(a), int(b)) for a, b in zip(self.offsets[:-1], self.offsets[1:])]
        self.held: np.ndarray | None = None

    def __len__(self) -> int:
        return self.size

    def names(self) -> list[str]:
        """Channel labels ``group[k]`` (documentation only; the learner never sees them)."""
        return [f"{g.name}[{k}]" for g in self.groups for k in range(g.size)]

    def clear(self) -> None:
        """Forget the held reading (the next :meth:`read` cannot drop out)."""
        self.held = None

    def read(self, clean: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """One reading: ``clean`` plus noise, with dropped groups holding their last value.

        Parameters
        ----------
        clean : ndarray, shape (len(self),)
            Noise-free values.
        rng : numpy.random.Generator

        Returns
        -------
        ndarray
            The reading (a new array, also kept as :attr:`held`).
        """
        out = np.array(clean, dtype=float)
        if not (self.noisy or self.can_drop):
            self.held = out
            return out
        if self.noisy:
            out += self.sigma * rng.standard_normal(self.size)
        if self.can_drop:
            drop = rng.random(len(self.groups)) < self.dropout
            if self.held is not None:
                for k in np.flatnonzero(drop).tolist():
                    sl = self._slices[k]
                    out[sl] = self.held[sl]
        self.held = out
        return out
