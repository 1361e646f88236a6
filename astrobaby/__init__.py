"""astrobaby: a space robot that learns multiresolutional schemata, and an FMI co-simulation master.

The distribution installs this one import package; the repository's top-level folders are its
subpackages (``pyproject.toml``, ``[tool.setuptools.package-dir]``):

- :mod:`astrobaby.plant` -- the Exudyn thruster robot, its world and its sensors
- :mod:`astrobaby.controller` -- the multiresolutional schema learner and its knowledge base
- :mod:`astrobaby.cosim` -- the co-simulation master, scenarios and the command line
- :mod:`astrobaby.analysis` -- learning curves, stages, control analysis, the report
- :mod:`astrobaby.sweep` -- many runs (seeds, settings, baselines) as Dask tasks
- :mod:`astrobaby.gym` -- any scenario with episodes as a Gymnasium environment

Importing ``astrobaby`` imports none of them (``python -m astrobaby`` is the command line).
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("astrobaby")
except PackageNotFoundError:  # run from a checkout that was not installed
    __version__ = "0+unknown"

__all__ = ["__version__"]
