"""The multiresolutional schema learner and its knowledge base.

It sees numbers only: a percept vector, a goal value, an action vector with
bounds.  Nothing here may name what a channel means.  The component type
``schema-learner`` is registered on import.
"""

from collections.abc import Mapping
from typing import Any

from astrobaby.cosim.params import validate
from astrobaby.cosim.registry import register

from .learner import SchemaLearner
from .parameters import LearnerParams

__all__ = ["SchemaLearner", "LearnerParams", "schema_learner"]


@register("schema-learner", seeded=True, run_dir=True, permute=("percept", "action"))
def schema_learner(name: str, parameters: Mapping[str, Any]) -> SchemaLearner:
    """Factory of the ``schema-learner`` component type."""
    return SchemaLearner(name, validate(LearnerParams, parameters))
