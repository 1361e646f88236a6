"""The robot's world: the beacon, the currents and the obstacles.

Everything here is plain geometry on NumPy vectors (world frame, SI units) with
no Exudyn in it, so it is tested directly.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence

import numpy as np

__all__ = ["Beacon", "Currents", "Obstacles"]


class Beacon:
    """The goal point: static, moving with constant velocity, or along a path.

    Parameters
    ----------
    position : sequence of 3 float
        Position at the start time (static and constant-velocity modes), m.
    velocity : sequence of 3 float, optional
        Constant velocity, m/s: ``p(t) = position + velocity (t - t0)``.
    path : sequence of rows ``[t, x, y, z]``, optional
        Way points (s, m), linearly interpolated, held before the first and after
        the last row; ``t`` counts from the episode start :attr:`t0`.  In this
        mode ``position`` is not used.
    """

    def __init__(
        self,
        position: Sequence[float],
        velocity: Sequence[float] | None = None,
        path: Sequence[Sequence[float]] | None = None,
    ):
        self.position = np.array(position, dtype=float)
        self.velocity = None if velocity is None else np.array(velocity, dtype=float)
        self.path = None if path is None else np.array(path, dtype=float).reshape(-1, 4)
        self._times = None if self.path is None else self.path[:, 0].tolist()
        self.t0 = 0.0  #: episode start time, s

    @property
    def moving(self) -> bool:
        """Whether the position depends on time."""
        return self.velocity is not None or self.path is not None

    def at(self, t: float) -> np.ndarray:
        """Beacon position at time ``t`` (s), m (a new array)."""
        if self.path is not None:
            return self._interpolate(t)
        if self.velocity is not None:
            return self.position + self.velocity * (t - self.t0)
        return self.position.copy()

    def _interpolate(self, t: float) -> np.ndarray:
        t = t - self.t0
        times, rows = self._times, self.path
        if t <= times[0]:
            return rows[0, 1:].copy()
        if t >= times[-1]:
            return rows[-1, 1:].copy()
        k = bisect.bisect_right(times, t)
        t0, t1 = times[k - 1], times[k]
        w = (t - t0) / (t1 - t0)
        return (1.0 - w) * rows[k - 1, 1:] + w * rows[k, 1:]


class Currents:
    """A disturbance force field ``F(x, t) = F0 + A sin(2 pi t / period + k . x)``.

    Parameters
    ----------
    force : sequence of 3 float
        ``F0``, N (world frame).
    amplitude : sequence of 3 float
        ``A``, N (world frame); zero gives the constant field ``F0``.
    period : float
        s, > 0.
    wavenumber : sequence of 3 float
        ``k``, rad/m.
    """

    def __init__(self, force: Sequence[float], amplitude: Sequence[float], period: float, wavenumber: Sequence[float]):
        self.force = np.array(force, dtype=float)
        self.amplitude = np.array(amplitude, dtype=float)
        self.omega = 2.0 * math.pi / float(period)
        self.wavenumber = np.array(wavenumber, dtype=float)
        self.oscillating = bool(np.any(self.amplitude != 0.0))
        self.active = self.oscillating or bool(np.any(self.force != 0.0))

    def at(self, x: np.ndarray, t: float) -> np.ndarray:
        """Force on the robot at world position ``x`` (m) and time ``t`` (s), N."""
        if not self.oscillating:
            return self.force.copy()
        phase = self.omega * t + float(self.wavenumber @ x)
        return self.force + self.amplitude * math.sin(phase)


class Obstacles:
    """Spherical obstacles and the robot's collisions with them.

    The robot is a sphere of radius ``robot_radius``; it collides with an
    obstacle when the distance of the centres is below the sum of the radii.
    A collision is counted once per *entry*: per obstacle, when the segment
    travelled during a step touches the inflated sphere while the robot was
    outside it at the start of the step (so a fast pass through a thin obstacle
    between two samples is still counted).

    Parameters
    ----------
    centers : array_like, shape (n, 3)
        m, world frame.
    radii : array_like, shape (n,)
        m.
    robot_radius : float
        m.
    """

    def __init__(self, centers, radii, robot_radius: float):
        self.centers = np.array(centers, dtype=float).reshape(-1, 3)
        self.radii = np.array(radii, dtype=float).reshape(-1)
        self.reach = self.radii + float(robot_radius)
        self._reach2 = self.reach**2

    def __len__(self) -> int:
        return len(self.radii)

    def inside(self, x: np.ndarray) -> np.ndarray:
        """Per obstacle: whether the robot at ``x`` (m) overlaps it (bool array)."""
        d = self.centers - x
        return np.einsum("ij,ij->i", d, d) < self._reach2

    def entries(self, x0: np.ndarray, x1: np.ndarray, inside0: np.ndarray) -> tuple[int, np.ndarray]:
        """New collisions on the straight segment from ``x0`` to ``x1`` (m).

        Parameters
        ----------
        x0, x1 : ndarray, shape (3,)
            Positions at the start and the end of the step.
        inside0 : ndarray of bool
            :meth:`inside` at ``x0`` (carried from the previous step).

        Returns
        -------
        count : int
            Obstacles entered during the step.
        inside1 : ndarray of bool
            :meth:`inside` at ``x1``.
        """
        seg = x1 - x0
        rel = self.centers - x0
        L2 = float(seg @ seg)
        s = np.clip(rel @ seg / L2, 0.0, 1.0) if L2 > 0.0 else np.zeros(len(self.radii))
        closest = rel - s[:, None] * seg
        touched = np.einsum("ij,ij->i", closest, closest) < self._reach2
        d1 = self.centers - x1
        inside1 = np.einsum("ij,ij->i", d1, d1) < self._reach2
        return int(np.count_nonzero(touched & ~inside0)), inside1

    def nearest(self, x: np.ndarray) -> tuple[float, int]:
        """Surface distance (m, negative when overlapping) and index of the nearest obstacle.

        The surface distance is ``|x - c| - radius - robot_radius``.
        """
        d = np.sqrt(np.einsum("ij,ij->i", self.centers - x, self.centers - x)) - self.reach
        k = int(np.argmin(d))
        return float(d[k]), k
