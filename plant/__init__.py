"""The plant: an Exudyn model of the thruster robot, its world and its sensors.

Importing the package registers the component type ``exudyn-robot``
(:func:`astrobaby.plant.robot.exudyn_robot`) in :mod:`astrobaby.cosim.registry`; the
``astrobaby.components`` entry point ``plant = "plant"`` does that import.
"""

from .parameters import RobotParams
from .robot import ExudynRobot, RobotState, exudyn_robot
from .thrusters import ThrusterLayout, omni_layout, sub_layout

__all__ = ["ExudynRobot", "RobotState", "RobotParams", "exudyn_robot", "ThrusterLayout",
           "sub_layout", "omni_layout"]
