"""Sensors: beacon geometry in body axes, Gaussian noise and dropout.

Geometry
--------
With ``d`` the unit vector from the robot to a target expressed in body axes
(``d = R^T (target - x) / |target - x|``, ``R`` body -> world)::

    yaw      = atan2(d_y, d_x)
    pitch    = atan2(-d_z, hypot(d_x, d_y))
    off_axis = arccos(d_x)

so that ``d = Rz(yaw) Ry(pitch) e_x`` (the ZY Euler angles of the target
direction in body axes): a positive torque about body z reduces a positive yaw,
one about body y a positive pitch, and ``off_axis`` is the angle between the
nose (+x) and the target.  At zero distance the direction is taken as ``e_x``.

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

__all__ = ["direction_angles", "target_reading", "SensorGroup", "SensorSuite"]


def direction_angles(dx: float, dy: float, dz: float) -> tuple[float, float, float]:
    """Yaw, pitch and off-axis angle (rad) of the unit vector ``d`` in body axes."""
    yaw = math.atan2(dy, dx)
    pitch = math.atan2(-dz, math.hypot(dx, dy))
    off_axis = math.acos(max(-1.0, min(1.0, dx)))
    return yaw, pitch, off_axis


def target_reading(R: np.ndarray, x: np.ndarray, target: np.ndarray) -> tuple[float, float, float, float]:
    """Distance (m) and yaw, pitch, off-axis angle (rad) of ``target`` seen from the body.

    Parameters
    ----------
    R : ndarray, shape (3, 3)
        Rotation matrix body -> world.
    x : ndarray, shape (3,)
        Robot position, m, world frame.
    target : ndarray, shape (3,)
        Target position, m, world frame.
    """
    d = (target - x) @ R  # = R^T (target - x): the direction in body axes, unnormalized
    dx, dy, dz = d.tolist()
    dist = math.sqrt(dx * dx + dy * dy + dz * dz)
    if dist < 1e-12:
        return dist, 0.0, 0.0, 0.0
    inv = 1.0 / dist
    return (dist, *direction_angles(dx * inv, dy * inv, dz * inv))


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
