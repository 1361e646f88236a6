"""Validated component parameters.

Components describe their parameters as pydantic models (frozen, no extra
fields) and call :func:`validate`; a validation failure becomes a
:class:`~astrobaby.cosim.errors.ParameterError` whose ``path`` names the field, which
the scenario layer turns into ``file:line: components.<name>.parameters.<path>: ...``.

Numbers are strict in every :class:`Params` model, wherever they sit (a field, a
list's element, a union member): a float takes a float or an int, an int only an
int, a bool only a bool -- never a string (``'5'``), a bool where a number belongs
(``true``) or a float where an int does (``2.0``).  Floats are finite (no ``.inf``,
no ``.nan``) and ints lie in ``[-2**63, 2**63)`` unless a field says more; a
field's own bounds (``Field(le=...)``) say what a run can honour.
"""

from __future__ import annotations

import difflib
import re
import types
import typing
from collections.abc import Mapping
from typing import Any, TypeVar

import pydantic

from .errors import ParameterError

__all__ = ["Params", "merged", "validate", "first_error", "field_names", "fields_at", "strict_numbers", "INT_LIMIT"]

M = TypeVar("M", bound=pydantic.BaseModel)

#: the bound of an int without bounds of its own: the range of a C ``int64``
INT_LIMIT = 2**63


def strict_numbers(schema: Any) -> None:
    """Make the numbers of a pydantic core schema strict, finite and bounded, in place (module docstring).

    Walks the whole schema, so that the elements of lists, tuples, dicts and union members are
    covered as well as plain fields.  Bounds a field sets itself are kept.
    """
    if isinstance(schema, dict):
        kind = schema.get("type")
        if kind in ("int", "float", "bool"):
            schema["strict"] = True
        if kind == "float":
            schema["allow_inf_nan"] = False
        elif kind == "int":
            if "lt" not in schema and "le" not in schema:
                schema["lt"] = INT_LIMIT
            if "gt" not in schema and "ge" not in schema:
                schema["ge"] = -INT_LIMIT
        for value in schema.values():
            strict_numbers(value)
    elif isinstance(schema, list):
        for value in schema:
            strict_numbers(value)


class Params(pydantic.BaseModel):
    """Base for parameter models: frozen, unknown fields rejected, strict numbers (module docstring)."""

    model_config = pydantic.ConfigDict(extra="forbid", frozen=True)

    @classmethod
    def __get_pydantic_core_schema__(cls, source: Any, handler: pydantic.GetCoreSchemaHandler) -> Any:
        schema = handler(source)
        strict_numbers(schema)
        return schema


def merged(base: Mapping[str, Any], top: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` with ``top`` on top, nested mappings merged key by key (a preset under a block,
    ``--param perception.bins=2`` over a scenario's parameters)."""
    out = dict(base)
    for key, value in top.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merged(out[key], value)
        else:
            out[key] = value
    return out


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


def _alternatives(t) -> list:
    """``t`` with ``Annotated``, ``Optional`` and unions unwrapped: the types a value may take."""
    origin = typing.get_origin(t)
    if origin is typing.Annotated:
        return _alternatives(typing.get_args(t)[0])
    if origin in (typing.Union, types.UnionType):
        return [a for arg in typing.get_args(t) for a in _alternatives(arg)]
    return [t]


def _is_model(t) -> bool:
    return isinstance(t, type) and issubclass(t, pydantic.BaseModel)


def _inside(t, part) -> list:
    """The types found at ``part`` (a field name, a union tag, a key or an index) of a value of type ``t``."""
    out = []
    for a in _alternatives(t):
        origin, args = typing.get_origin(a), typing.get_args(a)
        if _is_model(a):
            if part in a.model_fields:
                out.append(a.model_fields[part].annotation)
            elif part == a.__name__:  # the union member pydantic tried
                out.append(a)
        elif isinstance(part, str) and _UNION_TAG.match(part):
            out.append(a)  # a non-model union member (``list[float]``, ...)
        elif isinstance(origin, type) and issubclass(origin, Mapping) and len(args) == 2:
            out.append(args[1])
        elif origin is tuple and isinstance(part, int) and args:
            out.append(args[0] if args[-1] is Ellipsis else args[min(part, len(args) - 1)])
        elif origin in (list, set, frozenset) and isinstance(part, int) and args:
            out.append(args[0])
    return out


def fields_at(model: type[pydantic.BaseModel], loc: tuple) -> set[str]:
    """The field names valid where the last element of ``loc`` (a pydantic error location, union
    tags included) sits: those of the model(s) that hold it -- not of any other model."""
    place = [model]
    for part in loc[:-1]:
        place = [inner for t in place for inner in _inside(t, part)]
    return {name for t in place for a in _alternatives(t) if _is_model(a) for name in a.model_fields}


def _with_input(msg: str, got: Any) -> str:
    """``msg`` naming the input once: "<msg>, got <input>".  A message with a "got" of its own
    (pydantic's "..., got a number with a fractional part", a validator's "..., got 3 values")
    becomes "..., got <input> (<what>)", unless what it got is already the input."""
    shown = repr(got)
    head, sep, what = msg.rpartition(", got ")
    if not sep:
        return msg if re.search(r"\bgot\b", msg) else f"{msg}, got {shown}"
    if re.match(re.escape(shown) + r"(?!\w)", what):
        return msg
    return f"{head}, got {shown} ({what})"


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


def _moved(model: type[pydantic.BaseModel] | None, path: tuple) -> str | None:
    """Where the flat field name at the end of ``path``, of an older version of ``model``, lives
    now (the model's ``moved`` class mapping), or None."""
    if model is None or not path or not isinstance(path[-1], str):
        return None
    return getattr(model, "moved", {}).get(path[-1])


def first_error(exc: pydantic.ValidationError, model: type[pydantic.BaseModel] | None = None) -> tuple[str, tuple]:
    """The first error of a pydantic validation as ``(message, path)``.

    With ``model``, an unknown field is answered with the closest known names.
    """
    errors = exc.errors()
    classes = model_names(model) if model is not None else set()
    # a misspelt field shows as "unknown" plus "missing": name the misspelling; else the error that
    # got deepest, as for a union the member that fits best ([1, 2, -inf] as a list, not as a float)
    err = next((e for e in errors if e.get("type") == "extra_forbidden"), None) or max(
        errors, key=lambda e: sum(not _is_union_tag(p, classes) for p in e.get("loc", ()))
    )
    path = tuple(p for p in err.get("loc", ()) if not _is_union_tag(p, classes))
    kind = err.get("type", "")
    if kind == "missing":
        return "missing required field", path
    if kind == "extra_forbidden":
        hint = ""
        if model is not None and path:
            known = sorted(fields_at(model, tuple(err.get("loc", ()))))
            close = difflib.get_close_matches(str(path[-1]), known, n=2)
            hint = f" (did you mean {' or '.join(map(repr, close))}?)" if close else ""
        moved = _moved(model, path)
        if moved and len(path) == 1:
            return f"unknown field: moved to {moved}", path
        if moved and not hint and not moved.startswith("nowhere"):  # a field put into another group
            hint = f" (it is {moved.split(' ')[0]})"
        return f"unknown field{hint}", path
    msg = err.get("msg", "invalid value")
    msg = msg.removeprefix("Value error, ")
    if "input" in err and kind not in ("missing",):
        got = err["input"]
        if not isinstance(got, (dict, list)) or len(repr(got)) < 60:
            msg = _with_input(msg, got)
    return msg, path


def validate(model: type[M], parameters: Mapping[str, Any] | None) -> M:
    """Validate ``parameters`` against ``model``; :class:`ParameterError` on failure."""
    try:
        return model.model_validate(dict(parameters or {}))
    except pydantic.ValidationError as exc:
        msg, path = first_error(exc, model)
        raise ParameterError(msg, path) from None
