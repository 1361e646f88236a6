"""Component types, registered by name.

``cosim`` imports neither ``plant`` nor ``controller``: they register their
component types here, and scenarios name them (``type: exudyn-robot``).
Packages are found through the ``astrobaby.components`` entry-point group
(``pyproject.toml`` lists ours: ``cosim.schedule``, ``cosim.fmu``, ``plant``,
``controller``),
so a third-party package adds types the same way.

A factory is ``factory(name, parameters) -> Slave``.  It validates the
parameters and raises :class:`~cosim.errors.ParameterError` naming the field.
A type registered with ``seeded=True`` takes an integer ``seed`` parameter;
when a scenario does not give one, it is derived from the scenario's seed and
the component's name (see :func:`cosim.scenario.component_seed`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from importlib.metadata import entry_points
from typing import Any

from .errors import ScenarioError
from .slave import Slave

__all__ = ["register", "factory", "is_seeded", "path_parameters", "component_types", "load_plugins"]

Factory = Callable[[str, Mapping[str, Any]], Slave]


class _Registry:
    def __init__(self) -> None:
        self._factories: dict[str, Factory] = {}
        self._seeded: set[str] = set()
        self._paths: dict[str, tuple[str, ...]] = {}
        self._loaded = False

    def register(self, type_name: str, fn: Factory, seeded: bool, paths: tuple[str, ...]) -> None:
        known = self._factories.get(type_name)
        if known is not None and known is not fn:
            raise ValueError(f"component type {type_name!r} is registered twice")
        self._factories[type_name] = fn
        if seeded:
            self._seeded.add(type_name)
        self._paths[type_name] = tuple(paths)

    def paths(self, type_name: str) -> tuple[str, ...]:
        self.load()
        return self._paths.get(type_name, ())

    def seeded(self, type_name: str) -> bool:
        self.load()
        return type_name in self._seeded

    def load(self) -> None:
        if self._loaded:
            return
        self._loaded = True
        for ep in entry_points(group="astrobaby.components"):
            ep.load()

    def get(self, type_name: str) -> Factory:
        self.load()
        try:
            return self._factories[type_name]
        except KeyError:
            known = ", ".join(sorted(self._factories))
            raise ScenarioError(f"unknown component type {type_name!r} (known: {known})") from None

    def names(self) -> list[str]:
        self.load()
        return sorted(self._factories)


_registry = _Registry()


def register(type_name: str, *, seeded: bool = False, paths: tuple[str, ...] = ()) -> Callable[[Factory], Factory]:
    """Decorator: register ``factory`` as component type ``type_name``.

    ``seeded``: the type takes an integer ``seed`` parameter (random noise,
    random actions) that the scenario fills in when it is not given.
    ``paths``: names of parameters that are file paths; a scenario resolves
    them relative to its own folder.
    """

    def deco(fn: Factory) -> Factory:
        _registry.register(type_name, fn, seeded, paths)
        return fn

    return deco


def factory(type_name: str) -> Factory:
    """The factory for ``type_name``; :class:`ScenarioError` if unknown."""
    return _registry.get(type_name)


def is_seeded(type_name: str) -> bool:
    """Whether ``type_name`` takes a ``seed`` parameter."""
    return _registry.seeded(type_name)


def path_parameters(type_name: str) -> tuple[str, ...]:
    """Names of the parameters of ``type_name`` that are file paths."""
    return _registry.paths(type_name)


def component_types() -> list[str]:
    """Names of all registered component types."""
    return _registry.names()


def load_plugins() -> None:
    """Import every package of the ``astrobaby.components`` entry points (idempotent)."""
    _registry.load()
