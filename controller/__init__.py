"""The multiresolutional schema learner and its knowledge base.

It sees numbers only: a percept vector, a goal value, an action vector with
bounds.  Nothing here may name what a channel means.  The component type
``schema-learner`` is registered when :mod:`astrobaby.controller.component` is
imported.  The package itself imports nothing (the learner is loaded when a
name below is first used), so that the command line starts at once.
"""

from astrobaby.lazy import attributes

__all__ = ["SchemaLearner", "LearnerParams", "schema_learner"]

_HOME = {"SchemaLearner": "learner", "LearnerParams": "parameters", "schema_learner": "component"}


__getattr__, __dir__ = attributes(__name__, _HOME)
