"""What co-simulation and model-exchange FMUs share as Slaves: :class:`FmuBase`.

Through fmpy's low-level classes: the model description is read once; value
references and value buffers are prepared once per list of variables
(:class:`~astrobaby.cosim.fmi.ValuePlan`), not per step.  FMI 3 arrays are
vectors (flattened row-major); structural parameters are set in configuration
mode.  FMI 2 scalars ``x[0]`` ... ``x[n-1]`` are declared as one vector ``x``
(:func:`~astrobaby.cosim.fmu.description.scalar_vectors`).  Outputs with a
settable start value are declared ``resettable``: a value set for one is kept
for the next (re)initialization.  The FMU's log messages go to the Python
logger ``astrobaby.fmu.<instance>`` (silent unless logging is configured: the
message before a failed call is part of its one-line error).  Loading the binary
leaves the working directory as it was, also when the load fails.

The base knows nothing of the interface a subclass runs.  A subclass --
:class:`~astrobaby.cosim.fmu.cs.FmuSlave` (co-simulation),
:class:`~astrobaby.cosim.fmu.me.MeFmuSlave` (model exchange) -- gives:

- ``interface``: ``"cs"`` or ``"me"``, the interface it opens the FMU with;
- :meth:`FmuBase._fmu_class`: fmpy's class for the FMU's version;
- :meth:`FmuBase._interface`: the model description's element for it
  (``coSimulation`` or ``modelExchange``: model identifier, FMU state);
- :meth:`FmuBase._enter_step_mode`: what follows initialization, before the first step;
- :meth:`~astrobaby.cosim.slave.Slave.step`.
"""

from __future__ import annotations

import abc
import collections
import ctypes
import difflib
import logging
import os
import weakref
from collections.abc import Mapping, Sequence
from typing import Any

from fmpy import calloc, free
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.model_description import ModelVariable

from ..errors import FmuError, ParameterError
from ..fmi import OpenedFmu, ValuePlan, accessors, kind_of, open_fmu, value_type
from ..slave import Slave, Variable
from .description import convert_start, scalar_vectors, start_only
from .params import FmuParams

__all__ = ["FmuBase", "FmuState"]

_LEVELS = [logging.INFO, logging.WARNING, logging.WARNING, logging.ERROR, logging.CRITICAL, logging.INFO]
# Without a configured handler, Python prints warnings and errors to stderr (its "last resort"): an FMU's
# error would show twice, once so and once in the one-line error that quotes it.  Configure logging to see them.
logging.getLogger("astrobaby.fmu").addHandler(logging.NullHandler())


class FmuState:
    """An FMU state handle, freed when no longer referenced (or with the FMU)."""

    def __init__(self, owner: FmuBase, ptr):
        self.ptr = ptr
        self._finalizer = weakref.finalize(self, owner._free_state, ptr)


class FmuBase(Slave):
    """An FMU as a Slave, whatever its interface.  See the module docstring."""

    #: the interface a subclass runs, ``"cs"`` or ``"me"`` (the FMU is opened for it)
    interface: str

    def __init__(self, name: str, params: FmuParams, opened: OpenedFmu | None = None):
        self.name = name
        self.params = params
        self.where = f"FMU {params.fmu}"
        self.opened = opened if opened is not None else open_fmu(params.fmu, self.interface)
        self._cleanup = weakref.finalize(self, self.opened.cleanup)
        md = self.opened.md
        self._md_vars = {v.name: v for v in md.modelVariables if value_type(v) is not None}
        self._by_vr = {(v.type, v.valueReference): v for v in md.modelVariables}
        self._vectors = scalar_vectors(self._md_vars) if params.vectors and self.opened.version == 2 else {}
        self._start = self._check_start(params.start)
        self._sizes = {n: self._size(v) for n, v in self._md_vars.items()}
        self._sizes.update({n: len(e) for n, e in self._vectors.items()})
        for name, value in self._start.items():
            if isinstance(value, list) and len(value) != self._sizes[name]:
                raise ParameterError(
                    f"{self.where}: {name} is an array of {self._sizes[name]}; "
                    f"give {self._sizes[name]} values, got {len(value)}",
                    ("start", name),
                )
        self._start_only = {n for n, v in self._md_vars.items() if start_only(v)}
        self._start_only |= {n for n, e in self._vectors.items() if all(map(start_only, e))}
        self._variables = self._declare(md)
        self.log = logging.getLogger(f"astrobaby.fmu.{name}")
        self.messages: collections.deque[str] = collections.deque(maxlen=20)
        self._fmu = None
        self._initialized = False
        self._plans: dict[tuple, ValuePlan] = {}
        self._last_get: tuple = (None, None)
        self._last_set: tuple = (None, None)
        self._set_params: dict[str, Any] = {}
        self._parameters = {n for n, v in self._md_vars.items() if v.causality in ("parameter", "structuralParameter")}
        self._parameters |= {n for n, e in self._vectors.items() if e[0].name in self._parameters}

    # -- what a subclass gives ----------------------------------------------------

    @abc.abstractmethod
    def _fmu_class(self) -> type:
        """fmpy's class for this FMU's version and the subclass's interface."""

    @abc.abstractmethod
    def _interface(self) -> Any:
        """The model description's element for the interface (``coSimulation`` / ``modelExchange``)."""

    @abc.abstractmethod
    def _enter_step_mode(self, start_time: float) -> None:
        """After initialization (the FMU's ``exitInitializationMode``): get ready for the first step."""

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
                    (x for x in self._md_vars.values() if x.valueReference == d.valueReference), None
                )
                value = self._start.get(ref.name, ref.start) if ref is not None else None
                if value is None:
                    raise FmuError(
                        f"{self.where}: dimension of {v.name} refers to value reference "
                        f"{d.valueReference}, which has no start value"
                    )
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
            if name in first:  # an FMI 2 vector, where its element 0 is
                vec = first[name]
                out.append(
                    Variable(
                        vec,
                        kind_of(v),
                        (self._sizes[vec],),
                        value_type(v),
                        unit=v.unit or "",
                        description=v.description or "",
                        direct_feedthrough=any(feed.get(x.name, False) for x in self._vectors[vec]),
                        resettable=vec in self._start_only,
                    )
                )
            if name in members:
                continue
            n = self._sizes[name]
            out.append(
                Variable(
                    name,
                    kind_of(v),
                    (n,) if n is not None else (),
                    value_type(v),
                    unit=v.unit or "",
                    description=v.description or "",
                    direct_feedthrough=feed.get(name, False),
                    resettable=name in self._start_only,
                )
            )
        return out

    def _check_start(self, start: Mapping[str, Any]) -> dict[str, Any]:
        out = {}
        for name, value in start.items():
            if name in self._vectors:
                elements = self._vectors[name]
                if not (isinstance(value, list) and len(value) == len(elements)):
                    raise ParameterError(
                        f"{self.where}: {name} is a vector of {len(elements)}; "
                        f"give a list of {len(elements)} values, got {value!r}",
                        ("start", name),
                    )
                for k, x in enumerate(value):
                    out.update(self._check_start({elements[k].name: x}))
                continue
            v = self._md_vars.get(name)
            if v is None:
                close = difflib.get_close_matches(name, list(self._md_vars) + list(self._vectors), n=3, cutoff=0.5)
                hint = f" (did you mean {' or '.join(map(repr, close))}?)" if close else ""
                raise ParameterError(f"{self.where} has no variable {name!r}{hint}", ("start", name))
            if v.causality in ("output", "local", "calculatedParameter") and v.initial not in ("exact", "approx"):
                raise ParameterError(
                    f"{self.where}: {name} is a {v.causality} whose start value cannot be set", ("start", name)
                )
            out[name] = convert_start(value, value_type(v), v, self.where)
        return out

    def fmi_type(self, name: str) -> str:
        """The FMI type of variable ``name`` as the model description has it (``Real``, ``Float64``, ...)."""
        v = self._vectors[name][0] if name in self._vectors else self._md_vars[name]
        return v.type

    # -- Slave ----------------------------------------------------------------

    def variables(self) -> Sequence[Variable]:
        return self._variables

    def setup(self, start_time: float) -> None:
        o = self.opened
        cwd = os.getcwd()
        try:
            self._fmu = self._fmu_class()(
                guid=o.md.guid,
                unzipDirectory=str(o.unzipdir),
                modelIdentifier=self._interface().modelIdentifier,
                instanceName=self.name,
            )
        except Exception as exc:
            raise FmuError(f"{self.where}: cannot load its binary: {_load_failure(exc, o.unzipdir)}") from exc
        finally:
            os.chdir(cwd)  # fmpy loads from the binary's folder, and stays there when the load fails
        self._accs = accessors(self._fmu, o.version)
        self._instantiate()
        self._initialize(start_time)

    def _instantiate(self) -> None:
        o = self.opened
        _import_installed_pythonfmu()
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
            why = self._last_message() or (
                f" (the FMU gave no reason; was its binary built for this modelDescription.xml, GUID {o.md.guid}?)"
            )
            raise FmuError(f"{self.where}: failed to instantiate{why}") from exc

    def _initialize(self, start_time: float) -> None:
        """Start values, initialization mode, then :meth:`_enter_step_mode`."""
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
        self._plans.clear()  # plans bind the instance
        self._last_get = self._last_set = (None, None)
        self._enter_step_mode(start_time)

    def _plan(self, names: Sequence[str]) -> ValuePlan:
        key = tuple(names)
        plan = self._plans.get(key)
        if plan is None:
            try:
                variables = [tuple(self._vectors[n]) if n in self._vectors else self._md_vars[n] for n in names]
            except KeyError as exc:
                raise FmuError(f"{self.where}: no variable {exc.args[0]!r}") from None
            sizes = [self._sizes[n] or 1 for n in names]
            plan = self._plans[key] = ValuePlan(
                self._fmu, self._accs, variables, sizes, [self._sizes[n] is not None for n in names]
            )
        return plan

    def _set_values(self, values: Mapping[str, Any]) -> None:
        if values:
            self._plan(list(values)).set(list(values.values()))

    def set(self, values: Mapping[str, Any]) -> None:
        for k in values:
            if k in self._parameters or k in self._start_only:  # applied at (re)initialization
                self._set_params[k] = values[k]
        if not self._start_only.isdisjoint(values):  # start values of outputs: only then
            values = {k: v for k, v in values.items() if k not in self._start_only}
            if not values:
                return
        try:
            self._set_plan(tuple(values)).set(list(values.values()))
        except FMICallException as exc:
            raise FmuError(f"{self.where}: setting {', '.join(values)} failed: {exc}{self._last_message()}") from exc

    def get(self, names: Sequence[str]) -> list[Any]:
        try:
            return self._get_plan(names).get()
        except FMICallException as exc:
            raise FmuError(f"{self.where}: getting values failed: {exc}{self._last_message()}") from exc

    def get_bytes(self, names: Sequence[str]) -> bytes | None:
        """:meth:`get` as the values' float64 bytes in order (what ``struct`` packs as ``"<d…"``), without
        making the values; None when they are not all float64 or a subclass has a ``get`` of its own.
        The isolated child answers with them."""
        if type(self).get is not FmuBase.get:
            return None
        try:
            plan = self._get_plan(names)
            return plan.get_bytes() if plan.packed else None
        except FMICallException as exc:
            raise FmuError(f"{self.where}: getting values failed: {exc}{self._last_message()}") from exc

    def set_bytes(self, keys: tuple[str, ...], data: bytes, offset: int) -> bool:
        """:meth:`set` of float64 values given as their bytes in order, from ``offset`` to the end of ``data``.
        False, and nothing set, where the values themselves are needed: inputs not all float64,
        parameters or start values among them, a subclass with a ``set`` of its own (model exchange)."""
        if type(self).set is not FmuBase.set or not (
            self._parameters.isdisjoint(keys) and self._start_only.isdisjoint(keys)
        ):
            return False
        try:
            plan = self._set_plan(keys)
            if not plan.packed:
                return False
            plan.set_bytes(data, offset)
        except FMICallException as exc:
            raise FmuError(f"{self.where}: setting {', '.join(keys)} failed: {exc}{self._last_message()}") from exc
        return True

    def _get_plan(self, names: Sequence[str]) -> ValuePlan:
        if names is not self._last_get[0]:  # the master asks with the same list every step
            self._last_get = (names, self._plan(names))
        return self._last_get[1]

    def _set_plan(self, keys: tuple[str, ...]) -> ValuePlan:
        if keys != self._last_set[0]:  # the same inputs every step
            self._last_set = (keys, self._plan(keys))
        return self._last_set[1]

    @property
    def can_get_state(self) -> bool:
        return bool(self._interface().canGetAndSetFMUstate)

    def get_state(self) -> FmuState:
        if not self.can_get_state:
            return super().get_state()
        return FmuState(self, self._fmu.getFMUState())

    def set_state(self, state: FmuState) -> None:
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
        return f" (the FMU says: {' '.join(self.messages[-1].split())})" if self.messages else ""


def _load_failure(exc: Exception, unzipdir) -> str:
    """fmpy's "Failed to load shared library /tmp/x/binaries/p/m.so. /tmp/x/binaries/p/m.so: why" as
    ``binaries/p/m.so: why``: the path inside the FMU, once (the folder it was extracted to is temporary)."""
    text = " ".join(str(exc).split()).replace(f"{unzipdir}{os.sep}", "")
    head, sep, why = text.partition(". ")
    if head.startswith("Failed to load shared library ") and sep:
        library = head.removeprefix("Failed to load shared library ")
        return why if why.startswith(f"{library}: ") else f"{library}: {why}"
    return text


def _import_installed_pythonfmu() -> None:
    """Import the installed pythonfmu (if there is one) before an FMU runs in this process: a
    pythonfmu FMU's slave imports ``pythonfmu`` and, when it is not imported yet, takes the copy
    in its own resources folder, which has no binaries -- an ``astrobaby export`` later in the
    same process would then build FMUs without any (:func:`astrobaby.cosim.export.installed_builder`)."""
    try:
        import pythonfmu  # noqa: F401
    except ImportError:
        pass
