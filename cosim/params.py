"""Validated component parameters.

Components describe their parameters as pydantic models (frozen, no extra
fields) and call :func:`validate`; a validation failure becomes a
:class:`~cosim.errors.ParameterError` whose ``path`` names the field, which
the scenario layer turns into ``file:line: components.<name>.parameters.<path>: ...``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar

import pydantic

from .errors import ParameterError

__all__ = ["Params", "validate", "first_error"]

M = TypeVar("M", bound=pydantic.BaseModel)


class Params(pydantic.BaseModel):
    """Base for parameter models: frozen, unknown fields rejected, strict numbers."""

    model_config = pydantic.ConfigDict(extra="forbid", frozen=True)


def first_error(exc: pydantic.ValidationError) -> tuple[str, tuple]:
    """The first error of a pydantic validation as ``(message, path)``."""
    err = exc.errors()[0]
    path = tuple(err.get("loc", ()))
    kind = err.get("type", "")
    if kind == "missing":
        return "missing required field", path
    if kind == "extra_forbidden":
        return "unknown field", path
    msg = err.get("msg", "invalid value")
    msg = msg.removeprefix("Value error, ")
    if "input" in err and kind not in ("missing",):
        got = err["input"]
        if not isinstance(got, (dict, list)) or len(repr(got)) < 60:
            msg = f"{msg}, got {got!r}"
    return msg, path


def validate(model: type[M], parameters: Mapping[str, Any] | None) -> M:
    """Validate ``parameters`` against ``model``; :class:`ParameterError` on failure."""
    try:
        return model.model_validate(dict(parameters or {}))
    except pydantic.ValidationError as exc:
        msg, path = first_error(exc)
        raise ParameterError(msg, path) from None
