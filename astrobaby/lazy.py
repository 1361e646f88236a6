"""Names of a package that are imported from its modules when first used (PEP 562).

A room's ``__init__`` imports nothing, so that ``astrobaby --help`` does not load
Exudyn or the learner; ``from astrobaby.plant import ExudynRobot`` still works.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from importlib import import_module

__all__ = ["attributes"]


def attributes(package: str, homes: Mapping[str, str]) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` for ``package``, whose name ``n`` lives in its module ``homes[n]``."""

    def getattr_(name: str) -> object:
        if name in homes:
            return getattr(import_module(f".{homes[name]}", package), name)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def dir_() -> list[str]:
        return sorted(set(homes) | {"__doc__", "__name__", "__path__", "__spec__"})

    return getattr_, dir_
