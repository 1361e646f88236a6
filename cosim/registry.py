"""Component types, registered by name.

``cosim`` imports neither ``plant`` nor ``controller``: they register their
component types here, and scenarios name them (``type: exudyn-robot``).
Packages are found through the ``astrobaby.components`` entry-point group, one
entry point per type, named after it (``pyproject.toml`` lists ours:
``exudyn-robot = "astrobaby.plant.robot"``, ...), so that a scenario imports only
the packages of the types it names; a third-party package adds types the same way.

A factory is ``factory(name, parameters) -> Slave``.  It validates the
parameters and raises :class:`~astrobaby.cosim.errors.ParameterError` naming the field.
What a type declares when it registers (:class:`TypeInfo`) tells the scenario
what to fill in for it: a ``seed`` derived from the scenario's seed and the
component's name (:func:`astrobaby.cosim.scenario.component_seed`), file paths resolved
against the scenario's folder, the run's results folder, and which variables
``channel_permutation`` permutes.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from importlib.metadata import entry_points
from typing import Any

from .errors import ScenarioError
from .slave import Slave

__all__ = ["register", "factory", "info", "TypeInfo", "is_seeded", "path_parameters", "component_types", "load_plugins"]

Factory = Callable[[str, Mapping[str, Any]], Slave]


@dataclass(frozen=True)
class TypeInfo:
    """A registered component type.

    Attributes
    ----------
    factory : callable
    seeded : bool
        Takes an integer ``seed`` parameter (noise, random actions).
    paths : tuple of str
        Parameters that are file paths (relative to the scenario file).
    run_dir : bool
        Keeps files of its own: takes ``run_dir`` (the results folder of the
        run, or None) and ``resume`` (an earlier run's folder to continue from,
        or None) parameters, and takes its files from ``resume`` itself (see
        :mod:`astrobaby.cosim.slave`, "Results folder and resuming").
    permute : tuple of str
        Vector variables whose channels ``channel_permutation`` permutes and sign-flips.
    """

    factory: Factory
    seeded: bool = False
    paths: tuple[str, ...] = ()
    run_dir: bool = False
    permute: tuple[str, ...] = ()


class _Registry:
    def __init__(self) -> None:
        self._types: dict[str, TypeInfo] = {}
        self._loaded = False
        self._points = None

    def register(self, type_name: str, entry: TypeInfo) -> None:
        known = self._types.get(type_name)
        if known is not None and known.factory is not entry.factory:
            raise ValueError(f"component type {type_name!r} is registered twice")
        self._types[type_name] = entry

    def load(self, type_name: str | None = None) -> None:
        """Import the package that provides ``type_name`` (its entry point's name), or every package."""
        if self._loaded or (type_name is not None and type_name in self._types):
            return
        if self._points is None:  # scanning the installed distributions is slow: once
            self._points = entry_points(group="astrobaby.components")
        points = self._points
        if type_name is not None:
            named = [ep for ep in points if ep.name == type_name]
            if named:
                for ep in named:
                    ep.load()
                return
        self._loaded = True  # an unknown name: every package, for the list of known ones
        for ep in points:
            ep.load()

    def get(self, type_name: str) -> TypeInfo:
        self.load(type_name)
        try:
            return self._types[type_name]
        except KeyError:
            self.load()
            if type_name in self._types:
                return self._types[type_name]
            known = ", ".join(sorted(self._types))
            raise ScenarioError(f"unknown component type {type_name!r} (known: {known})") from None

    def names(self) -> list[str]:
        self.load()
        return sorted(self._types)


_registry = _Registry()


def register(
    type_name: str,
    *,
    seeded: bool = False,
    paths: tuple[str, ...] = (),
    run_dir: bool = False,
    permute: tuple[str, ...] = (),
) -> Callable[[Factory], Factory]:
    """Decorator: register ``factory`` as component type ``type_name`` (see :class:`TypeInfo`)."""

    def deco(fn: Factory) -> Factory:
        _registry.register(type_name, TypeInfo(fn, seeded, tuple(paths), run_dir, tuple(permute)))
        return fn

    return deco


def info(type_name: str) -> TypeInfo:
    """What ``type_name`` declared; :class:`ScenarioError` if unknown."""
    return _registry.get(type_name)


def factory(type_name: str) -> Factory:
    """The factory for ``type_name``; :class:`ScenarioError` if unknown."""
    return _registry.get(type_name).factory


def is_seeded(type_name: str) -> bool:
    return _registry.get(type_name).seeded


def path_parameters(type_name: str) -> tuple[str, ...]:
    return _registry.get(type_name).paths


def component_types() -> list[str]:
    """Names of all registered component types."""
    return _registry.names()


def load_plugins() -> None:
    """Import every package of the ``astrobaby.components`` entry points (idempotent)."""
    _registry.load()
