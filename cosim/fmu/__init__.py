"""The ``fmu`` component type: any FMI 2.0 / 3.0 FMU as a Slave.

The choice of interface is made here, above both: a co-simulation FMU (or one
with both interfaces) becomes a :class:`~astrobaby.cosim.fmu.cs.FmuSlave`, a
model-exchange one (or ``interface: me``) a
:class:`~astrobaby.cosim.fmu.me.MeFmuSlave`, integrated with CVode.  They are
siblings over :class:`~astrobaby.cosim.fmu.base.FmuBase`, as fmpy's
``FMU2Slave`` and ``FMU2Model`` over ``_FMU2``:

- :mod:`~astrobaby.cosim.fmu.params` -- :class:`FmuParams`, FMUs installed by Python packages;
- :mod:`~astrobaby.cosim.fmu.description` -- FMI 2 scalars as vectors, start values;
- :mod:`~astrobaby.cosim.fmu.base` -- what both interfaces share;
- :mod:`~astrobaby.cosim.fmu.cs`, :mod:`~astrobaby.cosim.fmu.me` -- each interface's life cycle;
- :mod:`~astrobaby.cosim.fmu.isolated` (the proxy), :mod:`~astrobaby.cosim.fmu.child` (the process),
  :mod:`~astrobaby.cosim.fmu.protocol` (the pipe between them) -- ``isolate: true``: either slave in a
  child process of its own, so that a crash or a hang there ends the run with one line.

FMI 3 arrays are vectors (flattened row-major); structural parameters are set
in configuration mode.  FMI 2 has no arrays: scalars named ``x[0]`` ...
``x[n-1]`` (of one causality and type, all indices present) are declared as
one vector ``x`` of shape (n,), so that ``plant.x <- ...`` connects the whole
vector and ``plant.x[1]`` one element, as for any other slave (``vectors:
false`` keeps the scalars; start values may name either).  ``fmi2Discard`` /
``fmi3Discard`` become :data:`~astrobaby.cosim.slave.StepStatus.DISCARD` (the
master may roll back and retry with a smaller step); an FMU asking to terminate
(co-simulation: ``fmi2Terminated`` after a discard, FMI 3 ``terminateSimulation``;
model exchange: ``terminateSimulation`` of ``completedIntegratorStep`` or of the
event iteration) ends the run normally (:data:`~astrobaby.cosim.slave.StepStatus.TERMINATE`); one
failing is an :class:`~astrobaby.cosim.errors.FmuError`.  The FMU's log messages
go to the Python logger ``astrobaby.fmu.<instance>`` (silent unless logging is
configured; the last one is quoted in the error of a failed call).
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
        isolate: true                    # in a child process of its own (default false)
        step_timeout: 5.0                # s, any one FMI call of an isolated FMU (default: no bound)
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..errors import FmuError
from ..fmi import OpenedFmu, open_fmu
from ..params import validate
from ..registry import register
from ..slave import Slave
from .base import FmuBase, FmuState
from .cs import FmuSlave
from .description import scalar_vectors
from .isolated import IsolatedFmu
from .me import MeFmuSlave
from .params import FmuParams, package_file

__all__ = [
    "FmuBase",
    "FmuSlave",
    "MeFmuSlave",
    "IsolatedFmu",
    "FmuParams",
    "FmuState",
    "open_slave",
    "fmu",
    "package_file",
    "scalar_vectors",
]


def open_slave(name: str, params: FmuParams, opened: OpenedFmu | None = None) -> FmuBase:
    """The slave for an FMU: co-simulation when it has it (or ``interface`` says so), else model exchange.

    ``opened``: the FMU already extracted (an isolated FMU's child takes its proxy's), else it is opened here.
    """
    if opened is None:
        try:
            opened = open_fmu(params.fmu, params.interface)
        except FmuError as exc:
            if params.build_command and not Path(params.fmu).exists():
                raise FmuError(f"{exc}; build it first: {params.build_command}") from None
            raise
    cls = MeFmuSlave if opened.kind == "me" else FmuSlave
    return cls(name, params, opened)


@register("fmu", paths=("fmu",))
def fmu(name: str, parameters: Mapping[str, Any]) -> Slave:
    """Factory of the ``fmu`` component type: a :class:`FmuSlave`, or a :class:`MeFmuSlave` for model
    exchange; with ``isolate: true`` an :class:`IsolatedFmu`, which runs one of them in a child process."""
    params = validate(FmuParams, parameters)
    if not params.isolate:
        return open_slave(name, params)
    in_process = params.model_copy(update={"isolate": False, "step_timeout": None})  # what the child runs
    return IsolatedFmu(open_slave(name, in_process), params.step_timeout)
