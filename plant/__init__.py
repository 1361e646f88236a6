"""The plant: an Exudyn model of the thruster robot, its world and its sensors.

Importing :mod:`astrobaby.plant.robot` registers the component type ``exudyn-robot``
(:func:`astrobaby.plant.robot.exudyn_robot`) in :mod:`astrobaby.cosim.registry`; the
``astrobaby.components`` entry point ``exudyn-robot = "astrobaby.plant.robot"`` does
that import.  The package itself imports nothing (Exudyn is loaded when a name
below is first used), so that the command line starts at once.
"""

from importlib import import_module

__all__ = ["ExudynRobot", "RobotState", "RobotParams", "exudyn_robot", "ThrusterLayout",
           "sub_layout", "omni_layout"]

_HOME = {"ExudynRobot": "robot", "RobotState": "robot", "exudyn_robot": "robot", "RobotParams": "parameters",
         "ThrusterLayout": "thrusters", "sub_layout": "thrusters", "omni_layout": "thrusters"}


def __getattr__(name: str):
    if name in _HOME:
        return getattr(import_module(f".{_HOME[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
