"""An FMU's model description as a Slave sees it: FMI 2 scalars as vectors, start values.

Pure functions of fmpy's ``ModelVariable`` objects, used by
:class:`~astrobaby.cosim.fmu.base.FmuBase` when it declares its variables.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import Any

import numpy as np
from fmpy.model_description import ModelVariable

from ..errors import ParameterError

__all__ = ["scalar_vectors", "start_only", "convert_start"]

_ELEMENT = re.compile(r"^(.+)\[(\d+)\]$")


def scalar_vectors(variables: Mapping[str, ModelVariable]) -> dict[str, list[ModelVariable]]:
    """FMI 2 scalars ``x[0]`` ... ``x[n-1]`` that form a vector ``x``, by ``x``.

    Only complete runs from index 0 of one causality and one type count, and
    only where no variable is called ``x`` itself; 1-based names (``x[1]`` ...
    ``x[n]``, as Modelica tools write them) stay scalars.
    """
    found: dict[str, dict[int, ModelVariable]] = {}
    for name, v in variables.items():
        m = _ELEMENT.match(name)
        if m:
            found.setdefault(m.group(1), {})[int(m.group(2))] = v
    out = {}
    for base, items in found.items():
        elements = [items.get(k) for k in range(len(items))]
        if base in variables or None in elements:
            continue
        if len({(e.causality, e.type, e.variability) for e in elements}) == 1:
            out[base] = elements
    return out


def start_only(v: ModelVariable) -> bool:
    """An output or local whose start value can be set, before initialization only."""
    return v.causality in ("output", "local") and v.initial in ("exact", "approx") and v.variability != "constant"


def convert_start(value: Any, kind: str, v: ModelVariable, where: str) -> Any:
    """Check a start value against the variable's type; ParameterError if it does not fit.

    ``kind`` is the value type (``"real"``, ``"integer"``, ``"boolean"``,
    ``"string"``), ``where`` names the FMU in the message.
    """
    if v.dimensions:
        if not isinstance(value, list):
            raise ParameterError(f"{where}: {v.name} is an array; give a list", ("start", v.name))
        return [convert_start(x, kind, _Scalar(v), where) for x in value]
    names = {"real": "a Real", "integer": "an Integer", "boolean": "a Boolean", "string": "a String"}
    ok = {
        "real": isinstance(value, (int, float)) and not isinstance(value, bool),
        "integer": isinstance(value, int) and not isinstance(value, bool),
        "boolean": isinstance(value, bool),
        "string": isinstance(value, str),
    }[kind]
    if not ok:
        raise ParameterError(
            f"{where}: start value of {v.name} must be {names[kind]} ({v.type}), got {value!r}", ("start", v.name)
        )
    if kind == "real" and not math.isfinite(value):
        raise ParameterError(f"{where}: start value of {v.name} must be finite, got {value!r}", ("start", v.name))
    if kind == "integer":
        low, high = _INT_RANGE.get(v.type, _INT_RANGE["Integer"])
        if not low <= value <= high:
            raise ParameterError(
                f"{where}: start value of {v.name} must be in {low}..{high} ({v.type}), got {value!r}",
                ("start", v.name),
            )
    return float(value) if kind == "real" else value


#: the values of each FMI integer type (FMI 2 Integer and Enumeration are C ints)
_INT_RANGE = {
    t: (int(np.iinfo(d).min), int(np.iinfo(d).max))
    for t, d in {
        "Integer": np.int32,
        "Enumeration": np.int32,
        "Int8": np.int8,
        "UInt8": np.uint8,
        "Int16": np.int16,
        "UInt16": np.uint16,
        "Int32": np.int32,
        "UInt32": np.uint32,
        "Int64": np.int64,
        "UInt64": np.uint64,
    }.items()
}


class _Scalar:
    """One element of an array variable, for checking element types."""

    def __init__(self, v: ModelVariable):
        self.name, self.type, self.dimensions = v.name, v.type, []
