"""The co-simulation master: slaves, systems, algorithms, executions, scenarios.

``cosim`` knows nothing of the plant or the learner; component types come
from :mod:`astrobaby.cosim.registry`.
"""

from .errors import AstrobabyError, ConnectionSpecError, ParameterError, ScenarioError, SlaveError, StepError
from .slave import Slave, StepStatus, Variable

__all__ = [
    "AstrobabyError",
    "ConnectionSpecError",
    "ParameterError",
    "ScenarioError",
    "SlaveError",
    "StepError",
    "Slave",
    "StepStatus",
    "Variable",
]
