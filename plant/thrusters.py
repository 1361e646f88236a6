"""Thruster layouts: command channels, nozzles and the force/torque maps.

A layout is a list of command *channels*.  Each channel has a name, a command
range ``[lo, hi]`` (commands are clipped to it) and one or more nozzles; a
nozzle has a position ``r`` (body frame, m, relative to the centre of mass), a
unit direction ``e`` (body frame; the direction of the force on the robot) and a
maximum thrust ``f`` (N).  With the commands ``u`` (one per channel)::

    F_body = B_F @ u,   B_F[:, c] = sum_nozzles f e
    T_body = B_T @ u,   B_T[:, c] = sum_nozzles f (r x e)

Built-in layouts: :func:`sub_layout` (the paper's submarine-like robot: a one-way
main engine along +x plus roll/pitch/yaw couples) and :func:`omni_layout`
(forces along x, y, z through the centre of mass and couples about x, y, z).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["Nozzle", "Channel", "ThrusterLayout", "sub_layout", "omni_layout", "couple"]


@dataclass(frozen=True)
class Nozzle:
    """One nozzle.

    Parameters
    ----------
    position : tuple of 3 float
        Body frame, m, relative to the centre of mass.
    direction : tuple of 3 float
        Unit vector, body frame: direction of the force on the robot.
    max_thrust : float
        Thrust at command 1, N.
    """

    position: tuple[float, float, float]
    direction: tuple[float, float, float]
    max_thrust: float


@dataclass(frozen=True)
class Channel:
    """One command channel: a name, a command range and its nozzles."""

    name: str
    lo: float
    hi: float
    nozzles: tuple[Nozzle, ...]


class ThrusterLayout:
    """Channels and the maps ``B_F`` (N per command) and ``B_T`` (N m per command).

    Parameters
    ----------
    channels : sequence of Channel
    """

    def __init__(self, channels: Sequence[Channel]):
        self.channels = tuple(channels)
        n = len(self.channels)
        self.B_F = np.zeros((3, n))
        self.B_T = np.zeros((3, n))
        for c, ch in enumerate(self.channels):
            for nz in ch.nozzles:
                e = np.asarray(nz.direction, dtype=float)
                r = np.asarray(nz.position, dtype=float)
                self.B_F[:, c] += nz.max_thrust * e
                self.B_T[:, c] += nz.max_thrust * np.cross(r, e)
        self.lo = np.array([ch.lo for ch in self.channels], dtype=float)
        self.hi = np.array([ch.hi for ch in self.channels], dtype=float)

    @property
    def names(self) -> list[str]:
        """Channel names, in command order."""
        return [ch.name for ch in self.channels]

    def __len__(self) -> int:
        return len(self.channels)

    def clip(self, u: np.ndarray) -> np.ndarray:
        """Commands clipped to each channel's range (a new array)."""
        return np.minimum(np.maximum(u, self.lo), self.hi)

    def wrench(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Body force (N) and torque (N m) of the commands ``u`` (clipped first)."""
        uc = self.clip(np.asarray(u, dtype=float))
        return self.B_F @ uc, self.B_T @ uc


def couple(name: str, axis: int, max_torque: float, arm: float) -> Channel:
    """A reversible pair of nozzles forming a pure couple about body ``axis``.

    Two nozzles at ``+/- arm`` along the next axis push in opposite directions
    along the axis after it, each with thrust ``max_torque / (2 arm)``, so that
    command 1 gives torque ``max_torque`` about ``+axis`` and no net force.

    Parameters
    ----------
    name : str
    axis : {0, 1, 2}
        Body axis x, y or z.
    max_torque : float
        Torque at command 1, N m.
    arm : float
        Distance of each nozzle from the centre of mass, m.
    """
    a, b = (axis + 1) % 3, (axis + 2) % 3
    f = max_torque / (2.0 * arm)
    nozzles = []
    for sign in (1.0, -1.0):
        r = [0.0, 0.0, 0.0]
        e = [0.0, 0.0, 0.0]
        r[a] = sign * arm
        e[b] = sign  # e_a x e_b = e_axis, and (-e_a) x (-e_b) = e_axis
        nozzles.append(Nozzle(tuple(r), tuple(e), f))
    return Channel(name, -1.0, 1.0, tuple(nozzles))


def sub_layout(max_force: float = 2.0, max_torque: float = 0.2, arm: float = 0.5) -> ThrusterLayout:
    """The paper's submarine-like robot.

    Channel ``main`` (range [0, 1]): one nozzle at the tail ``(-arm, 0, 0)``
    pushing along body +x with ``max_force`` N, so the robot must point its nose
    (+x) at the beacon to reach it.  Channels ``roll``, ``pitch``, ``yaw``
    (range [-1, 1]): pure couples of ``max_torque`` N m about body x, y, z.
    """
    main = Channel("main", 0.0, 1.0, (Nozzle((-arm, 0.0, 0.0), (1.0, 0.0, 0.0), max_force),))
    return ThrusterLayout([main] + [couple(nm, k, max_torque, arm) for k, nm in enumerate(("roll", "pitch", "yaw"))])


def omni_layout(max_force: float = 2.0, max_torque: float = 0.2, arm: float = 0.5) -> ThrusterLayout:
    """Six channels ``fx, fy, fz`` (forces through the centre of mass) and
    ``tx, ty, tz`` (couples about x, y, z), all with range [-1, 1]."""
    forces = []
    for k, nm in enumerate(("fx", "fy", "fz")):
        e = [0.0, 0.0, 0.0]
        e[k] = 1.0
        forces.append(Channel(nm, -1.0, 1.0, (Nozzle((0.0, 0.0, 0.0), tuple(e), max_force),)))
    return ThrusterLayout(forces + [couple(nm, k, max_torque, arm) for k, nm in enumerate(("tx", "ty", "tz"))])
