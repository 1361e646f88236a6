"""Parameters of the ``exudyn-robot`` component (validated pydantic models).

Validate with :func:`astrobaby.cosim.params.validate`, e.g.
``validate(RobotParams, {"mass": -1})`` raises
:class:`~astrobaby.cosim.errors.ParameterError` with ``path == ("mass",)``.
All quantities are SI: m, kg, s, N, rad.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
import pydantic
from pydantic import Field

from astrobaby.cosim.params import Params

from .sensors import SensorGroup
from .thrusters import Channel, Nozzle, ThrusterLayout, omni_layout, sub_layout

__all__ = [
    "Vec3", "NozzleParams", "ChannelParams", "BeaconParams", "CurrentsParams",
    "ObstacleParams", "SensorGroupParams", "SensorParams", "RobotParams",
    "thruster_layout", "sensor_groups", "SENSOR_GROUPS",
]

Finite = Annotated[float, Field(allow_inf_nan=False)]
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Probability = Annotated[float, Field(ge=0, le=1)]
Vec3 = Annotated[tuple[Finite, ...], Field(min_length=3, max_length=3)]
Row4 = Annotated[tuple[Finite, ...], Field(min_length=4, max_length=4)]
Pair = Annotated[tuple[Finite, ...], Field(min_length=2, max_length=2)]
ZERO3 = (0.0, 0.0, 0.0)


class NozzleParams(Params):
    """One nozzle: ``position`` (body frame, m, from the centre of mass),
    ``direction`` (unit vector, body frame, the force on the robot), ``max`` (N)."""

    position: Vec3 = ZERO3
    direction: Vec3
    max: Positive

    @pydantic.field_validator("direction")
    @classmethod
    def _unit(cls, v):
        n = float(np.linalg.norm(v))
        if abs(n - 1.0) > 1e-6:
            raise ValueError(f"must be a unit vector (norm {n:.6g})")
        return v


class ChannelParams(Params):
    """A command channel: ``name``, command ``range`` [lo, hi] and ``nozzles``."""

    name: Annotated[str, Field(min_length=1)]
    range: Pair = (-1.0, 1.0)
    nozzles: Annotated[list[NozzleParams], Field(min_length=1)]

    @pydantic.field_validator("range")
    @classmethod
    def _ordered(cls, v):
        if not v[0] <= v[1]:
            raise ValueError("must be [lo, hi] with lo <= hi")
        return v


class BeaconParams(Params):
    """The beacon: static at ``position`` (m), or moving with ``velocity`` (m/s),
    or along ``path`` (rows [t, x, y, z], t from the episode start, linearly
    interpolated, held at the ends; ``position`` is then unused)."""

    position: Vec3 = (10.0, 0.0, 0.0)
    velocity: Vec3 | None = None
    path: Annotated[list[Row4], Field(min_length=1)] | None = None

    @pydantic.field_validator("path")
    @classmethod
    def _one_motion(cls, v, info: pydantic.ValidationInfo):
        if v is None:
            return v
        if info.data.get("velocity") is not None:
            raise ValueError("give either velocity or path, not both")
        t = [row[0] for row in v]
        if any(b <= a for a, b in zip(t, t[1:])):
            raise ValueError("path times must be strictly increasing")
        return v


class CurrentsParams(Params):
    """Disturbance field ``F(x, t) = force + amplitude sin(2 pi t / period + wavenumber . x)``
    (N, N, s, rad/m; world frame)."""

    force: Vec3 = ZERO3
    amplitude: Vec3 = ZERO3
    period: Positive = 10.0
    wavenumber: Vec3 = ZERO3


class ObstacleParams(Params):
    """A spherical obstacle: ``center`` (m, world) and ``radius`` (m)."""

    center: Vec3
    radius: Positive


class SensorGroupParams(Params):
    """A sensor group: ``enabled``, Gaussian ``noise`` sigma (in the group's unit)
    and ``dropout`` probability per reading (the group then holds its last value)."""

    enabled: bool = True
    noise: NonNegative = 0.0
    dropout: Probability = 0.0


def _off() -> SensorGroupParams:
    return SensorGroupParams(enabled=False)


class SensorParams(Params):
    """The sensor vector, group by group (in this order):

    ``distance`` (1, m) and ``angles`` (3: yaw, pitch, off_axis, rad) to the
    beacon, on by default; optional ``rates`` (3, body angular velocity, rad/s),
    ``velocity`` (3, body-frame velocity, m/s), ``obstacle_range`` (1, surface
    distance of the nearest obstacle, m, at most ``obstacle_max_range``) and
    ``obstacle_bearing`` (2: yaw, pitch of its centre, rad; zero beyond range).
    """

    distance: SensorGroupParams = SensorGroupParams()
    angles: SensorGroupParams = SensorGroupParams()
    rates: SensorGroupParams = Field(default_factory=_off)
    velocity: SensorGroupParams = Field(default_factory=_off)
    obstacle_range: SensorGroupParams = Field(default_factory=_off)
    obstacle_bearing: SensorGroupParams = Field(default_factory=_off)
    obstacle_max_range: Positive = 100.0
    #: include the off-axis angle in ``angles`` (else just the two Euler angles yaw, pitch)
    off_axis: bool = True
    #: the pitch of ``angles`` and ``obstacle_bearing``: the ZY Euler angle (``euler``), or the angle in
    #: the body's x-z plane as the yaw is in its x-y plane (``planes``; see :mod:`astrobaby.plant.sensors`)
    angle_convention: Literal["euler", "planes"] = "euler"


class RobotParams(Params):
    """Parameters of the ``exudyn-robot`` component.

    Attributes
    ----------
    mass : float
        kg, > 0.  Default 10.
    inertia : list
        Principal moments ``[Ixx, Iyy, Izz]`` or a full symmetric positive
        definite 3x3 tensor, kg m^2, body frame about the centre of mass.
        Default ``[1, 2, 2.5]``.
    radius : float
        Robot radius for collisions, m.  Default 0.5.
    layout : {"sub", "omni", "custom"}
        Built-in thruster layout, or ``custom`` with ``channels``.  Default "sub".
    channels : list of ChannelParams, optional
        The custom layout (required for, and only allowed with, ``custom``).
    max_force : float
        Built-in layouts: thrust of the main engine (sub) or of each force
        channel (omni), N.  Default 2.
    max_torque : float
        Built-in layouts: torque of each couple, N m.  Default 0.2.
    arm : float
        Built-in layouts: nozzle distance from the centre of mass, m.  Default 0.5.
    substeps : int
        RK44 steps per control step.  Default 10.
    seed : int
        Seed of the sensor-noise generator.  Default 0.
    start_position, start_rotation, start_velocity, start_angular_velocity
        Initial world position (m), rotation vector (rad), world velocity
        (m/s) and body angular velocity (rad/s).  Default zero.
    beacon, currents, obstacles, sensors
        See :class:`BeaconParams`, :class:`CurrentsParams`,
        :class:`ObstacleParams`, :class:`SensorParams`.
    """

    mass: Positive = 10.0
    inertia: list[Finite] | list[list[Finite]] = [1.0, 2.0, 2.5]
    radius: NonNegative = 0.5
    layout: Literal["sub", "omni", "custom"] = "sub"
    channels: Annotated[list[ChannelParams], Field(min_length=1)] | None = None
    max_force: Positive = 2.0
    max_torque: Positive = 0.2
    arm: Positive = 0.5
    substeps: Annotated[int, Field(ge=1)] = 10
    seed: Annotated[int, Field(ge=0)] = 0
    start_position: Vec3 = ZERO3
    start_rotation: Vec3 = ZERO3
    start_velocity: Vec3 = ZERO3
    start_angular_velocity: Vec3 = ZERO3
    beacon: BeaconParams = BeaconParams()
    currents: CurrentsParams = CurrentsParams()
    obstacles: list[ObstacleParams] = []
    sensors: SensorParams = SensorParams()

    @pydantic.field_validator("inertia")
    @classmethod
    def _inertia(cls, v):
        J = np.array(v, dtype=float)
        if J.shape == (3,):
            J = np.diag(J)
        elif J.shape != (3, 3):
            raise ValueError("must be 3 principal moments or a 3x3 tensor")
        if not np.allclose(J, J.T, rtol=1e-12, atol=1e-12 * np.abs(J).max()):
            raise ValueError("must be symmetric")
        p = np.linalg.eigvalsh(J)
        if p[0] <= 0.0:
            raise ValueError("must be positive definite")
        if p[2] > (p[0] + p[1]) * (1.0 + 1e-9):
            raise ValueError("principal moments violate the triangle inequality (not a physical body)")
        return v

    @pydantic.field_validator("channels")
    @classmethod
    def _channels(cls, v, info: pydantic.ValidationInfo):
        layout = info.data.get("layout", "sub")
        if v is not None and layout != "custom":
            raise ValueError(f"channels are only allowed with layout 'custom', not {layout!r}")
        if v is not None:
            names = [c.name for c in v]
            if len(set(names)) != len(names):
                raise ValueError("channel names must be unique")
        return v

    @pydantic.model_validator(mode="after")
    def _custom_needs_channels(self):
        if self.layout == "custom" and self.channels is None:
            raise ValueError("layout 'custom' needs channels")
        return self

    def inertia_tensor(self) -> np.ndarray:
        """The inertia as a 3x3 tensor, kg m^2."""
        J = np.array(self.inertia, dtype=float)
        return np.diag(J) if J.shape == (3,) else J


def thruster_layout(p: RobotParams) -> ThrusterLayout:
    """The :class:`~astrobaby.plant.thrusters.ThrusterLayout` described by ``p``."""
    if p.layout == "sub":
        return sub_layout(p.max_force, p.max_torque, p.arm)
    if p.layout == "omni":
        return omni_layout(p.max_force, p.max_torque, p.arm)
    return ThrusterLayout([
        Channel(c.name, c.range[0], c.range[1],
                tuple(Nozzle(n.position, n.direction, n.max) for n in c.nozzles))
        for c in p.channels
    ])


#: Sensor groups in the order of the sensor vector: (name, size, unit).
SENSOR_GROUPS = (
    ("distance", 1, "m"),
    ("angles", 3, "rad"),
    ("rates", 3, "rad/s"),
    ("velocity", 3, "m/s"),
    ("obstacle_range", 1, "m"),
    ("obstacle_bearing", 2, "rad"),
)


def sensor_groups(p: SensorParams) -> list[SensorGroup]:
    """The enabled :class:`~astrobaby.plant.sensors.SensorGroup` blocks, in vector order."""
    groups = []
    for name, size, unit in SENSOR_GROUPS:
        g = getattr(p, name)
        if name == "angles" and not p.off_axis:
            size = 2
        if g.enabled:
            groups.append(SensorGroup(name, size, unit, g.noise, g.dropout))
    return groups
