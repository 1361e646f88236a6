"""The ``schema-learner`` component type: its factory, registered in :mod:`astrobaby.cosim.registry`
when this module is imported (the ``astrobaby.components`` entry point ``schema-learner`` does that)."""

from collections.abc import Mapping
from typing import Any

from astrobaby.cosim.params import validate
from astrobaby.cosim.registry import register

from .learner import SchemaLearner
from .parameters import LearnerParams

__all__ = ["schema_learner"]


@register("schema-learner", seeded=True, run_dir=True, permute=("percept", "action"))
def schema_learner(name: str, parameters: Mapping[str, Any]) -> SchemaLearner:
    """Factory of the ``schema-learner`` component type."""
    return SchemaLearner(name, validate(LearnerParams, parameters))
