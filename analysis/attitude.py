"""The robot's attitude axes, linearised from the plant parameters of a scenario.

The beacon's direction in body axes is measured by two angles (``robot.angles``,
see :mod:`astrobaby.plant.sensors`): yaw, which a positive torque about body z reduces,
and pitch, which a positive torque about body y reduces.  About either axis,
near the nose-on attitude, the angle error ``e`` obeys the double integrator

    e'' = -alpha_max u,    alpha_max = T_max / I     (rad/s^2)

with ``u`` the command of the couple about that axis (``T_max`` the couple's
torque at full command, from the thruster layout; ``I`` the principal moment).
Analysis may know what channels mean (controller/ may not): this module reads
the robot component of the scenario and nothing else.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from astrobaby.cosim.params import validate
from astrobaby.cosim.scenario import Scenario
from astrobaby.plant.optimal import axis_limits
from astrobaby.plant.parameters import RobotParams, thruster_layout

from .runs import Run, RunError

__all__ = ["Axis", "Plant", "robot_plant", "scenario_plant", "double_integrator"]

#: (axis name, index in robot.angles, body axis the couple turns about)
_AXES = (("yaw", 0, 2), ("pitch", 1, 1))


@dataclass(frozen=True)
class Axis:
    """One attitude axis.

    Attributes
    ----------
    name : {"yaw", "pitch"}
    angle : int
        Index of its angle in ``robot.angles`` (rad).
    body_axis : int
        Body axis (0 x, 1 y, 2 z) its couple turns about.
    channel : int
        Index of the couple's command in ``robot.thrust``.
    bound : float
        Largest command magnitude of that channel.
    alpha_max : float
        Largest angular acceleration, rad/s^2 (torque at ``bound`` / moment of inertia).
    """

    name: str
    angle: int
    body_axis: int
    channel: int
    bound: float
    alpha_max: float


@dataclass(frozen=True)
class Plant:
    """The robot of a run: its name, attitude axes, main engine and limits."""

    name: str
    axes: tuple[Axis, ...]
    main: int | None  # index of the forward (main engine) channel in robot.thrust
    a_max: float  # largest forward acceleration, m/s^2
    channels: int  # length of robot.thrust


def double_integrator(alpha: float) -> control.StateSpace:
    """``e'' = -alpha u`` as a state space (states e, e'; input u; output e)."""
    return control.ss([[0.0, 1.0], [0.0, 0.0]], [[0.0], [-alpha]], [[1.0, 0.0]], [[0.0]])


def robot_plant(run: Run) -> Plant:
    """The (first) ``exudyn-robot`` component of the run's scenario, linearised."""
    plant = scenario_plant(run.scenario)
    if plant is None:
        raise RunError(f"{run.path}: the scenario has no exudyn-robot component to analyse")
    return plant


def scenario_plant(scenario: Scenario) -> Plant | None:
    """The (first) ``exudyn-robot`` component of ``scenario``, linearised; None if it has none."""
    names = [n for n, c in scenario.spec.components.items() if c.type == "exudyn-robot"]
    if not names:
        return None
    name = names[0]
    params = validate(RobotParams, scenario.spec.components[name].parameters)
    layout = thruster_layout(params)
    torque, forward = axis_limits(layout)
    moments = np.diag(params.inertia_tensor())
    reach = np.maximum(np.abs(layout.lo), np.abs(layout.hi))
    n_angles = 3 if params.sensors.off_axis else 2
    axes = []
    for axis_name, angle, body in _AXES:
        if torque[body] <= 1e-12 or angle >= n_angles:
            continue
        channel = int(np.argmax(np.abs(layout.B_T[body]) * reach))
        axes.append(
            Axis(
                axis_name,
                angle,
                body,
                channel,
                float(reach[channel]),
                float(abs(layout.B_T[body, channel]) * reach[channel] / moments[body]),
            )
        )
    main = None
    if forward > 0:
        main = int(np.argmax(np.maximum(layout.B_F[0] * layout.hi, layout.B_F[0] * layout.lo)))
    return Plant(name, tuple(axes), main, float(forward / params.mass), len(layout))
