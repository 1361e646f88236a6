"""Validated component parameters.

Components describe their parameters as pydantic models (frozen, no extra
fields) and call :func:`validate`; a validation failure becomes a
:class:`~astrobaby.cosim.errors.ParameterError` whose ``path`` names the field, which
the scenario layer turns into ``file:line: components.<name>.parameters.<path>: ...``.
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Mapping
from typing import Any, TypeVar

import pydantic

from .errors import ParameterError

__all__ = ["Params", "validate", "first_error", "field_names"]

M = TypeVar("M", bound=pydantic.BaseModel)


class Params(pydantic.BaseModel):
    """Base for parameter models: frozen, unknown fields rejected, strict numbers."""

    model_config = pydantic.ConfigDict(extra="forbid", frozen=True)


def field_names(model: type[pydantic.BaseModel], seen: set | None = None) -> set[str]:
    """Every field name of ``model`` and of the models nested in it."""
    seen = set() if seen is None else seen
    if model in seen:
        return set()
    seen.add(model)
    names = set()
    for name, info in model.model_fields.items():
        names.add(name)
        stack = [info.annotation]
        while stack:
            t = stack.pop()
            if isinstance(t, type) and issubclass(t, pydantic.BaseModel):
                names |= field_names(t, seen)
            stack.extend(getattr(t, "__args__", ()))
    return names


_UNION_TAG = re.compile(r"^(float|int|str|bool|none|list\[.*\]|dict\[.*\]|tuple\[.*\]|function-.*)$")


def model_names(model: type[pydantic.BaseModel]) -> set[str]:
    """Class names of ``model`` and of the models nested in it."""
    names, stack = set(), [model]
    while stack:
        t = stack.pop()
        if isinstance(t, type) and issubclass(t, pydantic.BaseModel):
            if t.__name__ in names:
                continue
            names.add(t.__name__)
            stack.extend(info.annotation for info in t.model_fields.values())
        stack.extend(getattr(t, "__args__", ()))
    return names


def _is_union_tag(part, classes: set[str]) -> bool:
    """Pydantic puts the union member tried (``RangeSpec``, ``list[float]``) into error locations."""
    return isinstance(part, str) and (part in classes or bool(_UNION_TAG.match(part)))


def first_error(exc: pydantic.ValidationError, model: type[pydantic.BaseModel] | None = None) -> tuple[str, tuple]:
    """The first error of a pydantic validation as ``(message, path)``.

    With ``model``, an unknown field is answered with the closest known names.
    """
    errors = exc.errors()
    # a misspelt field shows as "unknown" plus "missing": name the misspelling
    err = next((e for e in errors if e.get("type") == "extra_forbidden"), errors[0])
    classes = model_names(model) if model is not None else set()
    path = tuple(p for p in err.get("loc", ()) if not _is_union_tag(p, classes))
    kind = err.get("type", "")
    if kind == "missing":
        return "missing required field", path
    if kind == "extra_forbidden":
        hint = ""
        if model is not None and path:
            close = difflib.get_close_matches(str(path[-1]), sorted(field_names(model)), n=2)
            hint = f" (did you mean {' or '.join(map(repr, close))}?)" if close else ""
        return f"unknown field{hint}", path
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
        msg, path = first_error(exc, model)
        raise ParameterError(msg, path) from None
