"""The ``fmu`` component type: any FMI 2.0 / 3.0 co-simulation FMU as a Slave.

A model-exchange FMU (or ``interface: me``) becomes a
:class:`~astrobaby.cosim.fmu_me.MeFmuSlave` instead: :func:`open_slave` (and the ``fmu``
factory) pick the class from the FMU.

Through fmpy's low-level classes (``FMU2Slave``, ``FMU3Slave``): the model
description is read once; value references and value buffers are prepared
once per list of variables (:class:`~astrobaby.cosim.fmi.ValuePlan`), not per step.
FMI 3 arrays are vectors (flattened row-major); structural parameters are set
in configuration mode.  FMI 2 has no arrays: scalars named ``x[0]`` ...
``x[n-1]`` (of one causality and type, all indices present) are declared as
one vector ``x`` of shape (n,), so that ``plant.x <- ...`` connects the whole
vector and ``plant.x[1]`` one element, as for any other slave (``vectors:
false`` keeps the scalars; start values may name either).  ``fmi2Discard`` / ``fmi3Discard`` become
:data:`StepStatus.DISCARD` (the master may roll back and retry with a smaller
step); an FMU asking to terminate, or failing, is an :class:`FmuError`.  The
FMU's log messages go to the Python logger ``astrobaby.fmu.<instance>``.
Outputs with a settable start value (``initial="exact"``/``"approx"``) are
declared ``resettable``: a value set for one is kept for the next
(re)initialization, not written into the running FMU, so an episode reset can
draw an FMU's start state.  ``fmu`` may name a file installed by a Python
distribution, ``{package: crane-fmu, path: examples/HarmonicOscillator6D.fmu}``
(the distribution's name as pip knows it, the path among its installed files).

Scenario form::

    plant:
      type: fmu
      parameters:
        fmu: ../fmus/build/Plant.fmu      # relative to the scenario file, or {package: ..., path: ...}
        start: {m: 2.0, x0: [0, 1, 0]}   # parameters and start values
        vectors: true                    # FMI 2 scalars x[0]..x[n-1] as one vector x
        build_command: python fmus/thruster/build.py   # named in the error if the file is missing
        logging: false
        interface: cs                    # or me; default: cs when the FMU has it
"""

from __future__ import annotations

import collections
import difflib
import ctypes
import logging
import math
import re
import weakref
from collections.abc import Mapping, Sequence
from importlib import metadata
from pathlib import Path
from typing import Any, Literal

import pydantic
from fmpy import calloc, free
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy.fmi3 import FMU3Slave
from fmpy.model_description import ModelVariable

from .errors import FmuError, ParameterError
from .fmi import OpenedFmu, ValuePlan, accessors, check, kind_of, open_fmu, value_type
from .params import Params, validate
from .registry import register
from .slave import Slave, StepStatus, Variable

__all__ = ["FmuSlave", "FmuParams"]

_LEVELS = [logging.INFO, logging.WARNING, logging.WARNING, logging.ERROR, logging.CRITICAL, logging.INFO]


class FmuParams(Params):
    """Parameters of an ``fmu`` component."""

    fmu: str
    start: dict[str, Any] = {}
    vectors: bool = True
    build_command: str | None = None
    logging: bool = False
    tolerance: float | None = None
    interface: Literal["cs", "me"] | None = None

    @pydantic.field_validator("fmu", mode="before")
    @classmethod
    def _installed(cls, value: Any) -> Any:
        return package_file(value) if isinstance(value, Mapping) else value


def package_file(where: Mapping[str, Any]) -> str:
    """The path of a file installed by a Python distribution: ``{package: NAME, path: FILE}``.

    ``NAME`` is the distribution's name as pip knows it (``crane-fmu``),
    ``FILE`` the path among its installed files (``examples/HarmonicOscillator6D.fmu``).
    A ``ValueError`` says what is missing.
    """
    if set(where) != {"package", "path"} or not all(isinstance(v, str) for v in where.values()):
        raise ValueError("give a path, or {package: NAME, path: FILE} for a file installed by a Python package")
    name, path = where["package"], where["path"]
    try:
        dist = metadata.distribution(name)
    except metadata.PackageNotFoundError:
        raise ValueError(f"no installed package {name!r} (pip install {name})") from None
    located = Path(str(dist.locate_file(path)))
    if not located.is_file():
        fmus = sorted(str(f) for f in dist.files or () if f.name.endswith(".fmu"))
        raise ValueError(f"package {name!r} has no file {path!r}; its FMUs: {', '.join(fmus) or 'none'}")
    return str(located)


class _State:
    """An FMU state handle, freed when no longer referenced (or with the FMU)."""

    def __init__(self, owner: "FmuSlave", ptr):
        self.ptr = ptr
        self._finalizer = weakref.finalize(self, owner._free_state, ptr)


class FmuSlave(Slave):
    """An FMU as a Slave.  See the module docstring."""

    #: the interface this class runs
    interface: str = "cs"

    def __init__(self, name: str, params: FmuParams, opened: OpenedFmu | None = None):
        self.name = name
        self.params = params
        self.where = f"FMU {params.fmu}"
        self.opened = opened if opened is not None else open_fmu(params.fmu, self.interface)
        self._cleanup = weakref.finalize(self, self.opened.cleanup)
        md = self.opened.md
        self._md_vars = {v.name: v for v in md.modelVariables if value_type(v) is not None}
        self._by_vr = {(v.type, v.valueReference): v for v in md.modelVariables}
        self._vectors = (scalar_vectors(self._md_vars) if params.vectors and self.opened.version == 2
                         else {})
        self._start = self._check_start(params.start)
        self._sizes = {n: self._size(v) for n, v in self._md_vars.items()}
        self._sizes.update({n: len(e) for n, e in self._vectors.items()})
        for name, value in self._start.items():
            if isinstance(value, list) and len(value) != self._sizes[name]:
                raise ParameterError(f"{self.where}: {name} is an array of {self._sizes[name]}; "
                                     f"give {self._sizes[name]} values, got {len(value)}", ("start", name))
        self._start_only = {n for n, v in self._md_vars.items() if _start_only(v)}
        self._start_only |= {n for n, e in self._vectors.items() if all(map(_start_only, e))}
        self._variables = self._declare(md)
        self.log = logging.getLogger(f"astrobaby.fmu.{name}")
        self.messages: collections.deque[str] = collections.deque(maxlen=20)
        self._fmu = None
        self._initialized = False
        self._plans: dict[tuple, ValuePlan] = {}
        self._last_get: tuple = (None, None)
        self._last_set: tuple = (None, None)
        self._set_params: dict[str, Any] = {}
        self._parameters = {n for n, v in self._md_vars.items()
                            if v.causality in ("parameter", "structuralParameter")}
        self._parameters |= {n for n, e in self._vectors.items() if e[0].name in self._parameters}

    # -- model description ------------------------------------------------------

    def _size(self, v: ModelVariable) -> int | None:
        """Element count of an FMI 3 array (None for a scalar)."""
        if not v.dimensions:
            return None
        n = 1
        for d in v.dimensions:
            if d.start is not None:
                n *= int(d.start)
            else:
                ref = self._by_vr.get(("UInt64", d.valueReference)) or next(
                    (x for x in self._md_vars.values() if x.valueReference == d.valueReference), None)
                value = self._start.get(ref.name, ref.start) if ref is not None else None
                if value is None:
                    raise FmuError(f"{self.where}: dimension of {v.name} refers to value reference "
                                   f"{d.valueReference}, which has no start value")
                n *= int(value)
        return n

    def _declare(self, md) -> list[Variable]:
        feed = {}
        for u in md.outputs:
            deps = u.dependencies
            feed[u.variable.name] = deps is None or any(d.causality == "input" for d in deps)
        first = {e[0].name: name for name, e in self._vectors.items()}
        members = {x.name for e in self._vectors.values() for x in e}
        out = []
        for name, v in self._md_vars.items():
            if name in first:                        # an FMI 2 vector, where its element 0 is
                vec = first[name]
                out.append(Variable(vec, kind_of(v), (self._sizes[vec],), value_type(v),
                                    unit=v.unit or "", description=v.description or "",
                                    direct_feedthrough=any(feed.get(x.name, False)
                                                           for x in self._vectors[vec]),
                                    resettable=vec in self._start_only))
            if name in members:
                continue
            n = self._sizes[name]
            out.append(Variable(name, kind_of(v), (n,) if n is not None else (), value_type(v),
                                unit=v.unit or "", description=v.description or "",
                                direct_feedthrough=feed.get(name, False),
                                resettable=name in self._start_only))
        return out

    def _check_start(self, start: Mapping[str, Any]) -> dict[str, Any]:
        out = {}
        for name, value in start.items():
            if name in self._vectors:
                elements = self._vectors[name]
                if not (isinstance(value, list) and len(value) == len(elements)):
                    raise ParameterError(f"{self.where}: {name} is a vector of {len(elements)}; "
                                         f"give a list of {len(elements)} values, got {value!r}", ("start", name))
                for k, x in enumerate(value):
                    out.update(self._check_start({elements[k].name: x}))
                continue
            v = self._md_vars.get(name)
            if v is None:
                close = difflib.get_close_matches(name, list(self._md_vars) + list(self._vectors),
                                                  n=3, cutoff=0.5)
                hint = f" (did you mean {' or '.join(map(repr, close))}?)" if close else ""
                raise ParameterError(f"{self.where} has no variable {name!r}{hint}", ("start", name))
            if v.causality in ("output", "local", "calculatedParameter") and v.initial not in ("exact", "approx"):
                raise ParameterError(f"{self.where}: {name} is a {v.causality} whose start value cannot be set",
                                     ("start", name))
            out[name] = _convert(value, value_type(v), v, self.where)
        return out

    # -- Slave ----------------------------------------------------------------

    def variables(self) -> Sequence[Variable]:
        return self._variables

    def _fmu_class(self) -> type:
        """fmpy's class for this FMU's version and interface."""
        return FMU2Slave if self.opened.version == 2 else FMU3Slave

    def setup(self, start_time: float) -> None:
        o = self.opened
        iface = o.md.coSimulation if self.interface == "cs" else o.md.modelExchange
        try:
            self._fmu = self._fmu_class()(guid=o.md.guid, unzipDirectory=str(o.unzipdir),
                                          modelIdentifier=iface.modelIdentifier, instanceName=self.name)
        except Exception as exc:
            raise FmuError(f"{self.where}: cannot load the binary: {exc}") from exc
        self._accs = accessors(self._fmu, o.version)
        self._instantiate()
        self._initialize(start_time)

    def _instantiate(self) -> None:
        o = self.opened
        try:
            if o.version == 2:
                cb = fmi2CallbackFunctions()
                cb.logger = fmi2CallbackLoggerTYPE(self._log2)
                cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
                cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
                try:
                    from fmpy.logging import addLoggerProxy

                    addLoggerProxy(ctypes.byref(cb))
                except Exception:  # no native proxy for this platform: messages are unformatted
                    pass
                self._callbacks = cb
                self._fmu.instantiate(callbacks=cb, loggingOn=self.params.logging)
            else:
                self._fmu.instantiate(loggingOn=self.params.logging, logMessage=self._log3)
        except Exception as exc:
            self._fmu.component = None
            raise FmuError(f"{self.where}: failed to instantiate{self._last_message()}") from exc

    def _initialize(self, start_time: float) -> None:
        fmu, o = self._fmu, self.opened
        try:
            structural = {k: v for k, v in self._start.items() if self._md_vars[k].causality == "structuralParameter"}
            if structural:
                fmu.enterConfigurationMode()
                self._set_values(structural)
                fmu.exitConfigurationMode()
            if o.version == 2:
                fmu.setupExperiment(tolerance=self.params.tolerance, startTime=start_time)
            others = {k: v for k, v in self._start.items() if k not in structural}
            others.update(self._set_params)
            self._set_values(others)
            if o.version == 2:
                fmu.enterInitializationMode()
            else:
                fmu.enterInitializationMode(tolerance=self.params.tolerance, startTime=start_time)
            fmu.exitInitializationMode()
        except FMICallException as exc:
            raise FmuError(f"{self.where}: initialization failed: {exc}{self._last_message()}") from exc
        self._initialized = True
        self._plans.clear()                  # plans bind the instance
        self._last_get = self._last_set = (None, None)
        raw, comp = fmu._functions, fmu.component
        if self.interface != "cs":
            return
        if o.version == 2:
            do_step = raw["fmi2DoStep"]
            self._do_step = lambda t, dt: do_step(comp, t, dt, 0)
        else:
            self._ev, self._term, self._early, self._last = (ctypes.c_bool(), ctypes.c_bool(),
                                                            ctypes.c_bool(), ctypes.c_double())
            do_step, refs = raw["fmi3DoStep"], [ctypes.byref(x) for x in (self._ev, self._term, self._early, self._last)]
            self._do_step = lambda t, dt: do_step(comp, t, dt, False, *refs)

    def _plan(self, names: Sequence[str]) -> ValuePlan:
        key = tuple(names)
        plan = self._plans.get(key)
        if plan is None:
            try:
                variables = [tuple(self._vectors[n]) if n in self._vectors else self._md_vars[n]
                             for n in names]
            except KeyError as exc:
                raise FmuError(f"{self.where}: no variable {exc.args[0]!r}") from None
            sizes = [self._sizes[n] or 1 for n in names]
            plan = self._plans[key] = ValuePlan(self._fmu, self._accs, variables, sizes,
                                                [self._sizes[n] is not None for n in names])
        return plan

    def _set_values(self, values: Mapping[str, Any]) -> None:
        if values:
            self._plan(list(values)).set(list(values.values()))

    def set(self, values: Mapping[str, Any]) -> None:
        for k in values:
            if k in self._parameters or k in self._start_only:      # applied at (re)initialization
                self._set_params[k] = values[k]
        if not self._start_only.isdisjoint(values):   # start values of outputs: only then
            values = {k: v for k, v in values.items() if k not in self._start_only}
            if not values:
                return
        try:
            keys = tuple(values)
            if keys != self._last_set[0]:
                self._last_set = (keys, self._plan(keys))
            self._last_set[1].set(list(values.values()))
        except FMICallException as exc:
            raise FmuError(f"{self.where}: setting {', '.join(values)} failed: {exc}{self._last_message()}") from exc

    def get(self, names: Sequence[str]) -> list[Any]:
        try:
            if names is not self._last_get[0]:       # the master asks with the same list every step
                self._last_get = (names, self._plan(names))
            return self._last_get[1].get()
        except FMICallException as exc:
            raise FmuError(f"{self.where}: getting values failed: {exc}{self._last_message()}") from exc

    def step(self, t: float, dt: float) -> StepStatus:
        try:
            status = self._do_step(t, dt)
            if status > 1:
                check(status, "fmi2DoStep" if self.opened.version == 2 else "fmi3DoStep")
            if self.opened.version == 2:
                return StepStatus.OK
        except FMICallException as exc:
            if exc.status == 2 and not self._terminated():
                return StepStatus.DISCARD
            raise FmuError(f"{self.where}: doStep at t={t:.6g} failed with status "
                           f"{exc.status}{self._last_message()}") from exc
        if self._term.value:
            raise FmuError(f"{self.where}: the FMU asked to terminate at t={t:.6g}{self._last_message()}")
        if self._early.value and self._last.value < t + dt:
            return StepStatus.DISCARD
        return StepStatus.OK

    def _terminated(self) -> bool:
        if self.opened.version == 3:
            return False
        flag = ctypes.c_int(0)
        try:
            self._fmu.fmi2GetBooleanStatus(self._fmu.component, 3, ctypes.byref(flag))  # fmi2Terminated
        except FMICallException:
            return False
        return bool(flag.value)

    @property
    def can_get_state(self) -> bool:
        return bool(self.opened.md.coSimulation.canGetAndSetFMUstate)

    def get_state(self) -> _State:
        if not self.can_get_state:
            return super().get_state()
        return _State(self, self._fmu.getFMUState())

    def set_state(self, state: _State) -> None:
        if not self.can_get_state:
            return super().set_state(state)
        self._fmu.setFMUState(state.ptr)

    def _free_state(self, ptr) -> None:
        if self._fmu is not None and self._fmu.component is not None:
            try:
                self._fmu.freeFMUState(ptr)
            except Exception:
                pass

    def reset(self, start_time: float) -> None:
        try:
            self._fmu.reset()
        except FMICallException as exc:
            raise FmuError(f"{self.where}: cannot reset: {exc}{self._last_message()}") from exc
        self._initialized = False
        self._initialize(start_time)

    def terminate(self) -> None:
        fmu, self._fmu = self._fmu, None
        try:
            if fmu is not None and fmu.component is not None:
                if self._initialized:
                    try:
                        fmu.terminate()
                    except FMICallException:
                        pass
                fmu.freeInstance()
        finally:
            self._cleanup()

    # -- logging --------------------------------------------------------------

    def _log2(self, env, instance, status, category, message) -> None:
        self._log(status, category, message)

    def _log3(self, env, status, category, message) -> None:
        self._log(status, category, message)

    def _log(self, status: int, category: bytes | None, message: bytes | None) -> None:
        text = (message or b"").decode("utf-8", "replace")
        cat = (category or b"").decode("utf-8", "replace")
        self.messages.append(text)
        self.log.log(_LEVELS[status] if 0 <= status < len(_LEVELS) else logging.ERROR, "[%s] %s", cat, text)

    def _last_message(self) -> str:
        return f" (the FMU says: {self.messages[-1]})" if self.messages else ""


def _start_only(v: ModelVariable) -> bool:
    """An output or local whose start value can be set, before initialization only."""
    return v.causality in ("output", "local") and v.initial in ("exact", "approx") and v.variability != "constant"


def _convert(value: Any, kind: str, v: ModelVariable, where: str) -> Any:
    """Check a start value against the variable's type; ParameterError if it does not fit."""
    if v.dimensions:
        if not isinstance(value, list):
            raise ParameterError(f"{where}: {v.name} is an array; give a list", ("start", v.name))
        return [_convert(x, kind, _Scalar(v), where) for x in value]
    names = {"real": "a Real", "integer": "an Integer", "boolean": "a Boolean", "string": "a String"}
    ok = {
        "real": isinstance(value, (int, float)) and not isinstance(value, bool),
        "integer": isinstance(value, int) and not isinstance(value, bool),
        "boolean": isinstance(value, bool),
        "string": isinstance(value, str),
    }[kind]
    if not ok:
        raise ParameterError(f"{where}: start value of {v.name} must be {names[kind]} ({v.type}), "
                             f"got {value!r}", ("start", v.name))
    if kind == "real" and not math.isfinite(value):
        raise ParameterError(f"{where}: start value of {v.name} must be finite, got {value!r}", ("start", v.name))
    return float(value) if kind == "real" else value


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


_ELEMENT = re.compile(r"^(.+)\[(\d+)\]$")


class _Scalar:
    """One element of an array variable, for checking element types."""

    def __init__(self, v: ModelVariable):
        self.name, self.type, self.dimensions = v.name, v.type, []


def open_slave(name: str, params: FmuParams) -> FmuSlave:
    """The slave for an FMU: co-simulation when it has it (or ``interface`` says so), else model exchange."""
    try:
        opened = open_fmu(params.fmu, params.interface)
    except FmuError as exc:
        if params.build_command and not Path(params.fmu).exists():
            raise FmuError(f"{exc}; build it first: {params.build_command}") from None
        raise
    if opened.kind == "me":
        from .fmu_me import MeFmuSlave

        return MeFmuSlave(name, params, opened)
    return FmuSlave(name, params, opened)


@register("fmu", paths=("fmu",))
def fmu(name: str, parameters: Mapping[str, Any]) -> FmuSlave:
    """Factory of the ``fmu`` component type (a :class:`~astrobaby.cosim.fmu_me.MeFmuSlave` for model exchange)."""
    return open_slave(name, validate(FmuParams, parameters))
