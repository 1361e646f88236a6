"""A system: named slaves and the connections between their variables.

Connections are checked when they are added, with messages that name both
variables (as libcosim's ``system_structure``): ``Cannot connect
robot.thrust <- sched.u: shapes (4,) and (3,) differ``.  The plan that the
algorithm follows each step -- which outputs to read, which input buffers to
fill -- is prepared once by :meth:`System.plan`.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from .errors import ConnectionSpecError
from .slave import Slave, Variable
from .variables import VarRef

__all__ = ["Connection", "System", "InputPlan"]


@dataclass(frozen=True)
class Connection:
    """``dest <- source``: an output (or one element) feeding an input (or one element)."""

    dest: VarRef
    source: VarRef

    def __str__(self) -> str:
        return f"{self.dest} <- {self.source}"


@dataclass
class InputPlan:
    """How one input variable of one slave is filled each step.

    ``whole`` is the source when the whole variable is connected; otherwise
    ``buffer`` holds the vector and ``elements`` lists ``(dest_index, source,
    source_index)``; unconnected elements keep their initial value (0).
    """

    variable: str
    whole: tuple[str, str, int | None] | None = None
    buffer: np.ndarray | None = None
    elements: list[tuple[int, str, str, int | None]] = field(default_factory=list)


class System:
    """Slaves by name plus checked connections."""

    def __init__(self) -> None:
        self.slaves: dict[str, Slave] = {}
        self.connections: list[Connection] = []
        self._vars: dict[str, dict[str, Variable]] = {}
        self._filled: set[tuple[str, str, int | None]] = set()

    def add_slave(self, slave: Slave) -> None:
        if slave.name in self.slaves:
            raise ConnectionSpecError(f"a component called {slave.name!r} exists already")
        self.slaves[slave.name] = slave
        self._vars[slave.name] = {v.name: v for v in slave.variables()}

    def resolve(self, ref: VarRef) -> tuple[Variable, VarRef]:
        """The variable ``ref`` names, and ``ref`` normalised.

        A name like ``x[0]`` is first looked up literally (FMI 2 scalarised
        arrays are variables called ``x[0]``), then as element 0 of ``x``.
        """
        variables = self._vars.get(ref.component)
        if variables is None:
            raise KeyError(f"no component called {ref.component!r}")
        if ref.index is not None and f"{ref.variable}[{ref.index}]" in variables:
            name = f"{ref.variable}[{ref.index}]"
            return variables[name], VarRef(ref.component, name)
        var = variables.get(ref.variable)
        if var is None:
            known = ", ".join(sorted(variables)) or "none"
            raise KeyError(f"{ref.component} has no variable {ref.variable!r} (it has: {known})")
        if ref.index is not None:
            if not var.shape:
                raise KeyError(f"{ref.component}.{ref.variable} is a scalar and cannot be indexed")
            if ref.index >= var.shape[0]:
                raise KeyError(f"{ref} is out of range: {ref.component}.{ref.variable} has shape {var.shape}")
        return var, ref

    def connect(self, dest: VarRef, source: VarRef) -> Connection:
        """Add ``dest <- source`` after checking causality, shape and uniqueness."""
        what = f"Cannot connect {dest} <- {source}"
        try:
            dvar, dest = self.resolve(dest)
            svar, source = self.resolve(source)
        except KeyError as exc:
            raise ConnectionSpecError(f"{what}: {exc.args[0]}") from None
        if dvar.causality != "input":
            raise ConnectionSpecError(f"{what}: {dest.component}.{dvar.name} is an {dvar.causality}, not an input")
        if svar.causality != "output":
            raise ConnectionSpecError(f"{what}: {source.component}.{svar.name} is an {svar.causality}, not an output")
        dshape = () if dest.index is not None else dvar.shape
        sshape = () if source.index is not None else svar.shape
        if dshape != sshape:
            raise ConnectionSpecError(f"{what}: shapes {dshape} and {sshape} differ")
        if dvar.type != svar.type and "string" in (dvar.type, svar.type):
            raise ConnectionSpecError(f"{what}: types {dvar.type} and {svar.type} differ")
        keys = {(dest.component, dest.variable, dest.index), (dest.component, dest.variable, None)}
        if dest.index is None:
            keys |= {(dest.component, dest.variable, k) for k in range(dvar.size)}
        if keys & self._filled:
            raise ConnectionSpecError(f"{what}: {dest} is connected already")
        self._filled.add((dest.component, dest.variable, dest.index))
        conn = Connection(dest, source)
        self.connections.append(conn)
        return conn

    def variable(self, ref: VarRef) -> Variable:
        return self.resolve(ref)[0]

    def edges(self) -> set[tuple[str, str]]:
        """``(source slave, dest slave)`` pairs of the connection graph."""
        return {(c.source.component, c.dest.component) for c in self.connections}

    def input_plans(self, slave: str) -> list[InputPlan]:
        """The plans that fill the inputs of ``slave``, one per input variable."""
        plans: dict[str, InputPlan] = {}
        for c in self.connections:
            if c.dest.component != slave:
                continue
            var = self._vars[slave][c.dest.variable]
            plan = plans.setdefault(var.name, InputPlan(var.name))
            src = (c.source.component, c.source.variable, c.source.index)
            if c.dest.index is None:
                plan.whole = src
            else:
                if plan.buffer is None:
                    plan.buffer = np.zeros(var.shape)
                plan.elements.append((c.dest.index, *src))
        return list(plans.values())

    def output_names(self, extra: Iterable[VarRef] = ()) -> dict[str, list[str]]:
        """Per slave, the output variables that connections or ``extra`` refs read."""
        need: dict[str, list[str]] = {name: [] for name in self.slaves}
        refs = [c.source for c in self.connections] + list(extra)
        for r in refs:
            if r.variable not in need[r.component]:
                need[r.component].append(r.variable)
        return need
