"""Any registered component type as an FMI 2.0 co-simulation FMU, through pythonfmu.

:class:`SlaveFmu` is the pythonfmu model class of the FMUs that
:func:`astrobaby.cosim.export.export_fmu` writes.  It reads what to be from the FMU's
resources (``astrobaby_component.json``: the component type, its parameters,
the start values of its parameter variables) and wraps the :class:`Slave` that
the registry's factory makes from them:

* every vector variable of the slave becomes scalars ``name[k]`` (FMI 2 has no
  arrays); inputs and parameters keep their values here until they are passed on;
* the top-level scalar parameters of the component (``mass``, ``seed``, ...)
  are FMU parameters too (variability ``fixed``);
* the slave is made and set up when the FMU leaves initialization mode (or when
  an output is read in initialization mode), never at import or build time;
* ``fmi2DoStep`` passes the inputs, steps the slave and reads all its outputs once;
* FMU state: the slave's own ``get_state`` / ``set_state`` (bit-exact for the
  plant), serialized with :mod:`pickle`;
* ``fmi2Reset``: pythonfmu makes a fresh instance of this class, so the next
  initialization builds the slave anew from the parameters set then.

The FMU runs in the importing process's Python: astrobaby (and what the
component needs: Exudyn, NumPy) must be importable there.
"""

from __future__ import annotations

import json
import math
import pickle
import shutil
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from pythonfmu import Fmi2Slave
from pythonfmu.enums import Fmi2Causality, Fmi2Initial, Fmi2Variability
from pythonfmu.variables import Boolean, Integer, Real, String

from .slave import StepStatus

__all__ = ["SlaveFmu", "CONFIG", "scalar_parameters", "hold"]

#: the file in the FMU's resources that says which component the FMU is
CONFIG = "astrobaby_component.json"

_TYPES = {"real": Real, "integer": Integer, "boolean": Boolean, "string": String}


def scalar_parameters(parameters: dict[str, Any]) -> dict[str, Any]:
    """The top-level numbers and booleans of a component's parameters (its FMU parameters)."""
    return {k: v for k, v in parameters.items() if isinstance(v, (bool, int, float)) and k not in ("run_dir", "resume")}


class SlaveFmu(Fmi2Slave):
    """A component as an FMU (see the module docstring).  pythonfmu calls ``__init__``
    with ``instance_name`` and ``resources`` (the FMU's unzipped resources folder)."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.config = json.loads((Path(self.resources) / CONFIG).read_text(encoding="utf-8"))
        c = self.config
        self.modelName = c["model_name"]
        self.description = c.get("description")
        self.author = "astrobaby"
        self._settings = dict(scalar_parameters(c["parameters"]))
        self._values: dict[str, Any] = {}  # inputs and parameter variables, whole
        self._outputs: dict[str, Any] = {}
        self._changed: set[str] = set()  # inputs set since the last step
        self._slave = None
        self._mode = "instantiated"  # -> "initialization" -> "step"
        self._start_time = 0.0
        self._work: Path | None = None
        self._own_work = False
        self.run_dir = ""
        self._declare(self._make_slave(probe=True))  # variables only: setup() builds the model
        for name, value in self._settings.items():
            kind = Boolean if isinstance(value, bool) else Integer if isinstance(value, int) else Real
            self.register_variable(
                kind(
                    name,
                    causality=Fmi2Causality.parameter,
                    variability=Fmi2Variability.fixed,
                    initial=Fmi2Initial.exact,
                    description=f"component parameter {name}",
                    getter=lambda n=name: self._settings[n],
                    setter=lambda v, n=name: self._set_setting(n, v),
                )
            )
        if c.get("run_files") is not None:
            self.register_variable(
                String(
                    "run_dir",
                    causality=Fmi2Causality.parameter,
                    variability=Fmi2Variability.fixed,
                    initial=Fmi2Initial.exact,
                    description="folder the component keeps its files in (default: a temporary folder)",
                )
            )

    # -- variables ----------------------------------------------------------------------
    def _declare(self, slave) -> None:
        starts = self.config.get("starts", {})
        tunable = set(self.config.get("tunable", ()))
        for v in slave.variables():
            if v.causality == "local":
                continue
            cls = _TYPES[v.type]
            if v.causality in ("input", "parameter"):
                default = np.zeros(v.shape) if v.shape else (0.0 if v.type == "real" else 0)
                start = starts.get(v.name, default)
                self._values[v.name] = np.array(start, dtype=float) if v.shape else start
            for k, scalar in enumerate(_scalar_names(v.name, v.shape)):
                self.register_variable(
                    cls(
                        scalar,
                        **self._roles(v, tunable),
                        description=v.description or None,
                        getter=self._getter(v, k),
                        setter=self._setter(v, k),
                    )
                )

    @staticmethod
    def _roles(v, tunable: set[str]) -> dict:
        if v.causality == "input":
            return dict(
                causality=Fmi2Causality.input,
                variability=Fmi2Variability.continuous if v.type == "real" else Fmi2Variability.discrete,
            )
        if v.causality == "parameter":
            return dict(
                causality=Fmi2Causality.parameter,
                initial=Fmi2Initial.exact,
                variability=Fmi2Variability.tunable if v.name in tunable else Fmi2Variability.fixed,
            )
        return dict(
            causality=Fmi2Causality.output,
            initial=Fmi2Initial.calculated,
            variability=Fmi2Variability.continuous if v.type == "real" else Fmi2Variability.discrete,
        )

    def _getter(self, v, k: int):
        name, vector = v.name, bool(v.shape)
        if v.causality == "output":

            def get():
                if name not in self._outputs:
                    self._refresh()
                value = self._outputs.get(name)
                if value is None:  # before initialization: nothing computed yet
                    return 0.0
                return value[k] if vector else value
        else:

            def get():
                value = self._values[name]
                return value[k] if vector else value

        return get

    def _setter(self, v, k: int):
        name, vector, parameter = v.name, bool(v.shape), v.causality == "parameter"
        tunable = name in set(self.config.get("tunable", ()))

        def set_(value):
            if vector:
                self._values[name][k] = value
            else:
                self._values[name] = value
            if not parameter:
                self._changed.add(name)
            elif tunable and self._mode == "step":  # e.g. a learner's new episode
                self._slave.set({name: self._values[name]})
            elif self._mode == "initialization":
                self._invalidate()

        return set_ if v.causality != "output" else None

    def _set_setting(self, name: str, value) -> None:
        """A fixed parameter: it takes effect at the next initialization (after fmi2Reset in step mode)."""
        self._settings[name] = value
        if self._mode == "initialization":
            self._invalidate()

    def _invalidate(self) -> None:
        """A parameter changed in initialization mode: the slave is made anew when next needed."""
        self._slave = self._close(self._slave)
        self._outputs = {}

    # -- life cycle ---------------------------------------------------------------------
    def setup_experiment(self, start_time: float, stop_time=None, tolerance=None):
        self._start_time = float(start_time)

    def enter_initialization_mode(self):
        self._mode = "initialization"

    def exit_initialization_mode(self):
        self._ensure()
        self._mode = "step"

    def do_step(self, current_time: float, step_size: float) -> bool:
        slave = self._slave
        if self._changed:
            slave.set({n: _copy_value(self._values[n]) for n in self._changed})
            self._changed.clear()
        status = slave.step(current_time, step_size)
        self._outputs = dict(zip(self._output_names, slave.get(self._output_names)))
        return status is StepStatus.OK

    def terminate(self):
        self._slave = self._close(self._slave)
        self._mode = "terminated"

    def __del__(self):  # fmi2Reset and fmi2FreeInstance drop the instance without terminate
        try:
            self._slave = self._close(self._slave)
            if self._own_work and self._work is not None:
                shutil.rmtree(self._work, ignore_errors=True)
        except Exception:
            pass

    # -- FMU state ----------------------------------------------------------------------
    def _get_fmu_state(self) -> dict:
        self._ensure()
        return {
            "slave": self._slave.get_state(),
            "values": _copy(self._values),
            "outputs": _copy(self._outputs),
            "settings": dict(self._settings),
            "mode": self._mode,
        }

    def _set_fmu_state(self, state: dict) -> None:
        self._settings = dict(state["settings"])
        self._values = _copy(state["values"])
        self._ensure()
        self._slave.set_state(state["slave"])
        self._outputs = _copy(state["outputs"])
        self._mode = state["mode"]

    @staticmethod
    def _fmu_state_to_bytes(state: dict) -> bytes:
        return pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)

    @staticmethod
    def _fmu_state_from_bytes(data: bytes) -> dict:
        return pickle.loads(data)

    # -- the slave ----------------------------------------------------------------------
    def _make_slave(self, probe: bool = False):
        """The component, from its parameters and the FMU parameters set; ``probe``: only to
        learn its variables (no working folder)."""
        from . import registry

        c = self.config
        parameters = dict(c["parameters"])
        parameters.update(self._settings)
        if c.get("run_files") is not None and not probe:
            work = str(self._working_folder())  # holds the run files: the component resumes from it
            parameters["run_dir"], parameters["resume"] = work, work if c["run_files"] else None
        return registry.factory(c["type"])(self.instance_name, parameters)

    def _working_folder(self) -> Path:
        """The component's folder: ``run_dir`` or a temporary one, with the run files copied in."""
        if self._work is None:
            self._own_work = not self.run_dir
            self._work = Path(self.run_dir) if self.run_dir else Path(tempfile.mkdtemp(prefix="astrobaby-fmu-"))
            self._work.mkdir(parents=True, exist_ok=True)
            for name in self.config.get("run_files") or ():
                if not (self._work / name).exists():
                    shutil.copyfile(Path(self.resources) / name, self._work / name)
        return self._work

    def _ensure(self) -> None:
        """Make and set up the slave (if not yet), pass the parameter variables set since."""
        if self._slave is None:
            slave = self._make_slave()
            names = {v.name: v for v in slave.variables()}
            self._inputs = [n for n, v in names.items() if v.causality == "input"]
            self._output_names = [n for n, v in names.items() if v.causality == "output"]
            params = {
                n: self._values[n]
                for n, v in names.items()
                if v.causality == "parameter" and n not in set(self.config.get("tunable", ()))
            }
            if params:
                slave.set(params)
            slave.setup(self._start_time)
            self._slave = slave
            self._changed = set(self._inputs)  # the first step passes every input
            self._refresh()

    def _refresh(self) -> None:
        if self._mode == "instantiated":
            return
        self._ensure()
        self._outputs = dict(zip(self._output_names, self._slave.get(self._output_names)))

    @staticmethod
    def _close(slave):
        if slave is not None:
            slave.terminate()
        return None


_HELD: list[dict] = []


def hold(namespace: dict) -> None:
    """Keep one more reference to an FMU entry module's globals.

    pythonfmu 0.7.0's loader (``findClass`` in its C++ part) executes the entry
    module's text with the module's globals each time it makes an instance, and
    then releases a reference to those globals that it never took
    (``Py_DECREF`` of ``PyModule_GetDict``).  Our entry module defines no
    function that would keep its globals alive, so without this the second
    instance of an FMU in one process finds the module emptied ("module has no
    attribute 'AstroBabyFmu'") or crashes the process.  The entry module calls
    this on every execution, which balances each release.
    """
    _HELD.append(namespace)


def _scalar_names(name: str, shape: tuple) -> list[str]:
    return [name] if not shape else [f"{name}[{k}]" for k in range(math.prod(shape))]


def _copy_value(v):
    return v.copy() if isinstance(v, np.ndarray) else v


def _copy(values: dict) -> dict:
    return {k: _copy_value(v) for k, v in values.items()}
