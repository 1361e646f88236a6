"""The plant: an Exudyn model of the thruster robot, its world and its sensors.

Importing :mod:`astrobaby.plant.robot` registers the component type ``exudyn-robot``
(:func:`astrobaby.plant.robot.exudyn_robot`) in :mod:`astrobaby.cosim.registry`; the
``astrobaby.components`` entry point ``exudyn-robot = "astrobaby.plant.robot"`` does
that import.  The package itself imports nothing (Exudyn is loaded when a name
below is first used), so that the command line starts at once.
"""

from astrobaby.lazy import attributes

__all__ = ["ExudynRobot", "RobotState", "RobotParams", "exudyn_robot", "ThrusterLayout", "sub_layout", "omni_layout"]

_HOME = {
    "ExudynRobot": "robot",
    "RobotState": "robot",
    "exudyn_robot": "robot",
    "RobotParams": "parameters",
    "ThrusterLayout": "thrusters",
    "sub_layout": "thrusters",
    "omni_layout": "thrusters",
}


__getattr__, __dir__ = attributes(__name__, _HOME)
