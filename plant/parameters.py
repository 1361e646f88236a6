"""Parameters of the ``exudyn-robot`` component (validated pydantic models).

Validate with :func:`astrobaby.cosim.params.validate`, e.g.
``validate(RobotParams, {"mass": -1})`` raises
:class:`~astrobaby.cosim.errors.ParameterError` with ``path == ("mass",)``.
All quantities are SI: m, kg, s, N, rad.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

import numpy as np
import pydantic
from pydantic import Field

from astrobaby.cosim.params import Params

from .sensors import SensorGroup
from .thrusters import Channel, Nozzle, ThrusterLayout, omni_layout, sub_layout

__all__ = [
    "Vec3",
    "NozzleParams",
    "ChannelParams",
    "BeaconParams",
    "CurrentsParams",
    "ObstacleParams",
    "SensorGroupParams",
    "SensorParams",
    "RobotParams",
    "thruster_layout",
    "sensor_groups",
    "SENSOR_GROUPS",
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

    position: Vec3 = Field(ZERO3, description="Position in the body frame, from the centre of mass, m.")
    direction: Vec3 = Field(description="Unit vector in the body frame: the direction of the force on the robot.")
    max: Positive = Field(description="Thrust at command 1, N.")

    @pydantic.field_validator("direction")
    @classmethod
    def _unit(cls, v):
        n = math.hypot(*v)  # no overflow for huge components
        if abs(n - 1.0) > 1e-6:
            raise ValueError(f"must be a unit vector (norm {n:.6g})")
        return v


class ChannelParams(Params):
    """A command channel: ``name``, command ``range`` [lo, hi] and ``nozzles``."""

    name: Annotated[str, Field(min_length=1)] = Field(description="The channel's name, unique within the layout.")
    range: Pair = Field((-1.0, 1.0), description="Command range [lo, hi]; commands are clipped to it.")
    nozzles: Annotated[list[NozzleParams], Field(min_length=1)] = Field(
        description="The nozzles the channel's command drives (each at command × its ``max``)."
    )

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

    position: Vec3 = Field(
        (10.0, 0.0, 0.0),
        description="Position at the episode start (static or constant-velocity beacon), world frame, m.",
    )
    velocity: Vec3 | None = Field(
        None,
        description="Constant velocity, world frame, m/s: p(t) = position + velocity (t - t0), t0 the episode "
        "start (None: static).",
    )
    path: Annotated[list[Row4], Field(min_length=1)] | None = Field(
        None,
        description="Way points, rows [t, x, y, z] (s from the episode start, m; t strictly increasing), linearly "
        "interpolated and held at the ends; ``position`` is then unused. Not with ``velocity``.",
    )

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

    force: Vec3 = Field(ZERO3, description="F0, the steady part of the force, world frame, N.")
    amplitude: Vec3 = Field(
        ZERO3, description="A, the amplitude of the oscillating part, world frame, N (zero: a steady field)."
    )
    period: Positive = Field(10.0, description="T, the period of the oscillation in time, s.")
    wavenumber: Vec3 = Field(
        ZERO3, description="k, the wave vector of the oscillation in space, rad/m (zero: uniform in space)."
    )


class ObstacleParams(Params):
    """A spherical obstacle: ``center`` (m, world) and ``radius`` (m)."""

    center: Vec3 = Field(description="Centre, world frame, m.")
    radius: Positive = Field(description="Radius, m (the robot collides when its own ``radius`` touches it).")


class SensorGroupParams(Params):
    """A sensor group: ``enabled``, Gaussian ``noise`` sigma (in the group's unit)
    and ``dropout`` probability per reading (the group then holds its last value)."""

    enabled: bool = Field(True, description="Whether the group is part of the sensor vector.")
    noise: NonNegative = Field(
        0.0, description="Standard deviation of the Gaussian noise added to each reading, in the group's unit."
    )
    dropout: Probability = Field(
        0.0, description="Probability, per step, that the group repeats its last reading instead of a new one."
    )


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

    distance: SensorGroupParams = Field(
        SensorGroupParams(), description="Distance to the beacon (1 channel, m); on by default."
    )
    angles: SensorGroupParams = Field(
        SensorGroupParams(),
        description="Yaw, pitch and, with ``off_axis``, the off-axis angle of the beacon direction in body axes "
        "(3 or 2 channels, rad); on by default.",
    )
    rates: SensorGroupParams = Field(
        default_factory=_off, description="Body angular velocity (3 channels, rad/s); off by default."
    )
    velocity: SensorGroupParams = Field(
        default_factory=_off, description="Velocity in body axes (3 channels, m/s); off by default."
    )
    obstacle_range: SensorGroupParams = Field(
        default_factory=_off,
        description="Surface distance of the nearest obstacle (1 channel, m), at most ``obstacle_max_range``; off "
        "by default.",
    )
    obstacle_bearing: SensorGroupParams = Field(
        default_factory=_off,
        description="Yaw and pitch of the nearest obstacle's centre in body axes (2 channels, rad; zero beyond "
        "range); off by default.",
    )
    obstacle_max_range: Positive = Field(100.0, description="Range of the obstacle sensors, m.")
    off_axis: bool = Field(
        True,
        description="Include the off-axis angle (between the nose and the beacon, rad) in ``angles``; else yaw "
        "and pitch only.",
    )
    angle_convention: Literal["euler", "planes"] = Field(
        "euler",
        description="The pitch of ``angles`` and ``obstacle_bearing``: the ZY Euler angle (``euler``), or the "
        "angle in the body's x-z plane as the yaw is in its x-y plane (``planes``: each angle is "
        "small only when the beacon is ahead; see :mod:`astrobaby.plant.sensors`).",
    )


class RobotParams(Params):
    """Parameters of the ``exudyn-robot`` component.

    Each field's ``description`` says what it is, with its unit; docs/plant.md lists them all with
    their types and defaults (generated by docs/options.py).
    """

    mass: Positive = Field(10.0, description="Mass, kg.")
    inertia: list[Finite] | list[list[Finite]] = Field(
        [1.0, 2.0, 2.5],
        description="Principal moments [Ixx, Iyy, Izz], or a full symmetric positive definite 3x3 tensor, body "
        "frame about the centre of mass, kg m^2.",
    )
    radius: NonNegative = Field(0.5, description="The robot's radius for obstacle collisions, m.")
    layout: Literal["sub", "omni", "custom"] = Field(
        "sub",
        description="Thruster layout: ``sub`` (the paper's robot: a one-way main engine along the nose +x, range "
        "[0, 1], and roll, pitch, yaw couples, range [-1, 1]), ``omni`` (forces along and couples "
        "about x, y, z, range [-1, 1]), or ``custom`` with ``channels``.",
    )
    channels: Annotated[list[ChannelParams], Field(min_length=1)] | None = Field(
        None, description="The custom layout's channels (required for, and only allowed with, ``layout: custom``)."
    )
    max_force: Positive = Field(
        2.0,
        description="Built-in layouts: thrust of the main engine (sub) or of each force channel (omni) at command "
        "1, N.",
    )
    max_torque: Positive = Field(0.2, description="Built-in layouts: torque of each couple at command 1, N m.")
    arm: Positive = Field(0.5, description="Built-in layouts: distance of the nozzles from the centre of mass, m.")
    substeps: Annotated[int, Field(ge=1, le=10_000)] = Field(10, description="RK44 integration steps per control step.")
    seed: Annotated[int, Field(ge=0)] = Field(
        0,
        description="Seed of the sensor-noise generator; the master derives it from the scenario's seed and the "
        "component's name unless it is given.",
    )
    start_position: Vec3 = Field(ZERO3, description="Initial position, world frame, m.")
    start_rotation: Vec3 = Field(ZERO3, description="Initial attitude as a rotation vector (body to world), rad.")
    start_velocity: Vec3 = Field(ZERO3, description="Initial velocity, world frame, m/s.")
    start_angular_velocity: Vec3 = Field(ZERO3, description="Initial angular velocity, body frame, rad/s.")
    beacon: BeaconParams = Field(BeaconParams(), description="The beacon.")
    currents: CurrentsParams = Field(CurrentsParams(), description="The disturbance force field.")
    obstacles: list[ObstacleParams] = Field(
        [], description="Spherical obstacles; each entry into one is counted in the output ``collisions``."
    )
    sensors: SensorParams = Field(SensorParams(), description="The sensor vector, group by group.")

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
    return ThrusterLayout(
        [
            Channel(c.name, c.range[0], c.range[1], tuple(Nozzle(n.position, n.direction, n.max) for n in c.nozzles))
            for c in p.channels
        ]
    )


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
