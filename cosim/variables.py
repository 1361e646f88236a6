"""Variable references: ``component.variable`` or ``component.variable[k]``.

Used by connections (``robot.thrust[0] <- sched.u[1]``) and record lists.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

__all__ = ["VarRef", "parse_ref", "parse_connection", "element_names"]

# component . variable [index]; FMU variable names may hold dots, brackets, der(x), quotes
_REF = re.compile(r"^\s*([A-Za-z_][\w\-]*)\.(\S.*?)\s*(?:\[\s*(\d+)\s*\])?\s*$")


@dataclass(frozen=True)
class VarRef:
    """A reference to a whole variable (``index is None``) or one element."""

    component: str
    variable: str
    index: int | None = None

    def __str__(self) -> str:
        tail = f"[{self.index}]" if self.index is not None else ""
        return f"{self.component}.{self.variable}{tail}"


def parse_ref(text: str) -> VarRef:
    """Parse ``comp.var`` / ``comp.var[k]``; ``ValueError`` if malformed."""
    m = _REF.match(text) if isinstance(text, str) else None
    if not m:
        raise ValueError(f"not a variable reference of the form component.variable[index]: {text!r}")
    comp, var, idx = m.groups()
    return VarRef(comp, var, int(idx) if idx is not None else None)


def parse_connection(text: str) -> tuple[VarRef, VarRef]:
    """Parse ``dest <- source`` into ``(dest, source)``."""
    if not isinstance(text, str) or text.count("<-") != 1:
        raise ValueError(f"a connection reads 'dest.input <- source.output', got {text!r}")
    dest, source = text.split("<-")
    return parse_ref(dest), parse_ref(source)


def element_names(name: str, shape: tuple[int, ...]) -> list[str]:
    """Column names of a variable: ``[name]`` for a scalar, ``name[k]`` per element."""
    if not shape:
        return [name]
    return [f"{name}[{k}]" for k in range(shape[0])]
