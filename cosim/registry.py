"""Component types, registered by name.

``cosim`` imports neither ``plant`` nor ``controller``: they register their
component types here, and scenarios name them (``type: exudyn-robot``).
Packages are found through the ``astrobaby.components`` entry-point group
(``pyproject.toml`` lists ours: ``cosim.schedule``, ``plant``, ``controller``),
so a third-party package adds types the same way.

A factory is ``factory(name, parameters) -> Slave``.  It validates the
parameters and raises :class:`~cosim.errors.ParameterError` naming the field.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from importlib.metadata import entry_points
from typing import Any

from .errors import ScenarioError
from .slave import Slave

__all__ = ["register", "factory", "component_types", "load_plugins"]

Factory = Callable[[str, Mapping[str, Any]], Slave]


class _Registry:
    def __init__(self) -> None:
        self._factories: dict[str, Factory] = {}
        self._loaded = False

    def register(self, type_name: str, fn: Factory) -> None:
        known = self._factories.get(type_name)
        if known is not None and known is not fn:
            raise ValueError(f"component type {type_name!r} is registered twice")
        self._factories[type_name] = fn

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


def register(type_name: str) -> Callable[[Factory], Factory]:
    """Decorator: register ``factory`` as component type ``type_name``."""

    def deco(fn: Factory) -> Factory:
        _registry.register(type_name, fn)
        return fn

    return deco


def factory(type_name: str) -> Factory:
    """The factory for ``type_name``; :class:`ScenarioError` if unknown."""
    return _registry.get(type_name)


def component_types() -> list[str]:
    """Names of all registered component types."""
    return _registry.names()


def load_plugins() -> None:
    """Import every package of the ``astrobaby.components`` entry points (idempotent)."""
    _registry.load()
