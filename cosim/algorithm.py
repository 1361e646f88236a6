"""Fixed-step co-simulation algorithms: Gauss-Seidel and Jacobi.

An algorithm only decides how slaves are stepped and how values move along
connections; the clock, hooks and errors belong to :mod:`cosim.execution`.

* ``gauss-seidel`` (default): slaves step one after another in ``order``; a
  slave's inputs are the outputs of the slaves before it at the *end* of this
  step, and of the slaves after it at the start.  Without a given order, the
  topological order of the connection graph (cycles broken by declaration
  order).
* ``jacobi``: every slave's inputs are the outputs at the start of the step;
  all slaves step from the same values.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any, Literal

import numpy as np

from .errors import AstrobabyError, SlaveError, StepError
from .slave import StepStatus
from .system import InputPlan, System
from .variables import VarRef

__all__ = ["FixedStepAlgorithm", "topological_order", "blame"]

AlgorithmName = Literal["gauss-seidel", "jacobi"]


@contextmanager
def blame(name: str, call: str) -> Iterator[None]:
    """Turn an exception escaping a slave call into a :class:`SlaveError` naming the slave."""
    try:
        yield
    except AstrobabyError:
        raise
    except Exception as exc:
        raise SlaveError(f"{name}: {call} failed: {type(exc).__name__}: {exc}") from exc


def topological_order(names: Sequence[str], edges: Iterable[tuple[str, str]]) -> list[str]:
    """Order ``names`` so that sources come before their destinations.

    Kahn's algorithm, ties and cycles resolved by the order of ``names``
    (within a cycle, the earliest declared slave goes first).
    """
    deps = {n: set() for n in names}
    for src, dst in edges:
        if src != dst:
            deps[dst].add(src)
    order: list[str] = []
    left = list(names)
    while left:
        ready = [n for n in left if not (deps[n] - set(order))]
        pick = ready[0] if ready else left[0]
        order.append(pick)
        left.remove(pick)
    return order


class FixedStepAlgorithm:
    """Steps a :class:`~cosim.system.System` with a fixed step size.

    Parameters
    ----------
    system : System
    kind : {"gauss-seidel", "jacobi"}
    order : sequence of str, optional
        Gauss-Seidel order; default: topological order of the connections.
    read : iterable of VarRef
        Extra variables to read after each step (records, manipulators).
    """

    def __init__(self, system: System, kind: AlgorithmName = "gauss-seidel",
                 order: Sequence[str] | None = None, read: Iterable[VarRef] = ()):
        if kind not in ("gauss-seidel", "jacobi"):
            raise ValueError(f"unknown algorithm {kind!r} (known: gauss-seidel, jacobi)")
        self.system = system
        self.kind = kind
        names = list(system.slaves)
        self.order = list(order) if order else topological_order(names, system.edges())
        self._read = system.output_names(read)
        self._plans: dict[str, list[InputPlan]] = {n: system.input_plans(n) for n in names}
        self.values: dict[tuple[str, str], Any] = {}

    # -- values ---------------------------------------------------------------

    def value(self, ref: VarRef) -> Any:
        """Last value read of ``ref`` (a whole variable or one element)."""
        v = self.values[(ref.component, ref.variable)]
        return v if ref.index is None else v[ref.index]

    def read_outputs(self, name: str, t: float) -> None:
        """Read the variables of slave ``name`` that anything needs; NaN is an error."""
        names = self._read[name]
        if not names:
            return
        slave = self.system.slaves[name]
        for var, v in zip(names, slave.get(names)):
            if isinstance(v, np.ndarray):
                if v.dtype.kind == "f" and not np.isfinite(v).all():
                    raise SlaveError(f"{name}.{var} is not finite at t={t:.6g}: {v}")
            elif isinstance(v, float) and not np.isfinite(v):
                raise SlaveError(f"{name}.{var} is not finite at t={t:.6g}: {v}")
            self.values[(name, var)] = v

    def _source(self, src: tuple[str, str, int | None]) -> Any:
        v = self.values[(src[0], src[1])]
        return v if src[2] is None else v[src[2]]

    def set_inputs(self, name: str) -> None:
        """Move connected values into the inputs of slave ``name``."""
        plans = self._plans[name]
        if not plans:
            return
        values = {}
        for plan in plans:
            if plan.whole is not None:
                values[plan.variable] = self._source(plan.whole)
            else:
                buf = plan.buffer
                for k, *src in plan.elements:
                    buf[k] = self._source(src)
                values[plan.variable] = buf
        self.system.slaves[name].set(values)

    # -- life cycle -----------------------------------------------------------

    def initialize(self, start_time: float) -> None:
        """Set every slave up and make the start values consistent."""
        for name in self.order:
            with blame(name, "setup"):
                self.system.slaves[name].setup(start_time)
        self.exchange(start_time)

    def exchange(self, t: float, names: Sequence[str] | None = None) -> None:
        """Read outputs and pass them on without stepping (after setup or a reset)."""
        for name in names or self.order:
            with blame(name, "get"):
                self.read_outputs(name, t)
        for name in names or self.order:
            with blame(name, "set"):
                self.set_inputs(name)
                self.read_outputs(name, t)

    def do_step(self, t: float, dt: float) -> None:
        """Advance every slave from ``t`` to ``t + dt``; :class:`StepError` names failures."""
        jacobi = self.kind == "jacobi"
        slaves = self.system.slaves
        name = ""
        failed: list[str] = []
        try:
            if jacobi:
                for name in self.order:
                    self.set_inputs(name)
            for name in self.order:
                if not jacobi:
                    self.set_inputs(name)
                status = slaves[name].step(t, dt)
                if status is not StepStatus.OK:
                    failed.append(f"{name} returned {status.value}")
                    if not jacobi:
                        break
                elif not jacobi:
                    self.read_outputs(name, t + dt)
            if jacobi and not failed:
                for name in self.order:
                    self.read_outputs(name, t + dt)
        except AstrobabyError:
            raise
        except Exception as exc:
            raise SlaveError(f"{name}: step at t={t:.6g}: {type(exc).__name__}: {exc}") from exc
        if failed:
            raise StepError(f"step at t={t:.6g} with dt={dt:.6g} failed: " + "; ".join(failed))
