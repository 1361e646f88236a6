"""The multiresolutional schema learner and its knowledge base.

It sees numbers only: a percept vector, a goal value, an action vector with
bounds.  Nothing here may name what a channel means.  The component type
``schema-learner`` is registered when :mod:`astrobaby.controller.component` is
imported.  The package itself imports nothing (the learner is loaded when a
name below is first used), so that the command line starts at once.
"""

from importlib import import_module

__all__ = ["SchemaLearner", "LearnerParams", "schema_learner"]

_HOME = {"SchemaLearner": "learner", "LearnerParams": "parameters", "schema_learner": "component"}


def __getattr__(name: str):
    if name in _HOME:
        return getattr(import_module(f".{_HOME[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
