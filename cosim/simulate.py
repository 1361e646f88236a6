"""``astrobaby simulate``: one FMU through our master, results as an fmi-cross-check CSV.

The FMU becomes a one-component system (plus a ``schedule`` playing the
``--input`` CSV), run with the Jacobi algorithm so that the input over a step
``[t, t + h)`` is its value at ``t`` -- as fmpy and the fmi-cross-check rules
do.  Real inputs are interpolated linearly, other types held (step).
Defaults come from the FMU's ``DefaultExperiment``.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

from .algorithm import FixedStepAlgorithm
from .errors import ScenarioError
from .execution import Execution
from .fmu import FmuParams, FmuSlave, open_slave
from .observers import Progress, Recorder
from .scenario import MAX_STEPS
from .schedule import Schedule, ScheduleParams, nonfinite_row
from .system import System
from .variables import VarRef
from .yamlsrc import loads

__all__ = ["simulate_fmu", "read_input_csv", "parse_start"]


def read_input_csv(path: Path) -> tuple[list[float], dict[str, list[float]]]:
    """Time column and signals of an fmi-cross-check ``_in.csv`` file."""
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = [r for r in csv.reader(f) if r]
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if not rows or rows[0][0].strip().strip('"') != "time":
        raise ScenarioError(f"{path}:1: an input file starts with a 'time' column")
    names = [n.strip().strip('"') for n in rows[0]]
    cols: list[list[float]] = [[] for _ in names]
    for i, row in enumerate(rows[1:], start=2):
        if len(row) != len(names):
            raise ScenarioError(f"{path}:{i}: {len(row)} values for {len(names)} columns")
        for c, v in zip(cols, row):
            text = v.strip().lower()
            try:
                c.append(1.0 if text == "true" else 0.0 if text == "false" else float(text))
            except ValueError:
                raise ScenarioError(f"{path}:{i}: not a number: {v!r}") from None
    if len(cols[0]) == 0:
        raise ScenarioError(f"{path}: no rows")
    if any(b < a for a, b in zip(cols[0], cols[0][1:])):
        raise ScenarioError(f"{path}: time must be non-decreasing")
    return cols[0], dict(zip(names[1:], cols[1:]))


def parse_start(items: list[str]) -> dict[str, Any]:
    """``NAME=VALUE`` pairs; values read as YAML scalars (``1``, ``2.5``, ``1e-4``, ``true``, ``text``)."""
    out: dict[str, Any] = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or not name:
            raise ScenarioError(f"--start {item!r}: give NAME=VALUE")
        try:
            out[name.strip()] = loads(text, "--start")[0] if text.strip() else ""
        except ScenarioError as exc:
            raise ScenarioError(f"--start {item!r}: the value is not YAML ({str(exc).partition(': ')[2]})") from None
    return out


def simulate_fmu(
    fmu: Path,
    out: Path,
    input_csv: Path | None = None,
    start_time: float | None = None,
    stop_time: float | None = None,
    step_size: float | None = None,
    output_interval: float | None = None,
    outputs: list[str] | None = None,
    start: dict[str, Any] | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """Run one FMU and write ``out`` (first column ``time``, exact variable names)."""
    out = Path(out).resolve()  # whatever an FMU's code does with the working directory
    slave = open_slave("fmu", FmuParams(fmu=str(fmu), start=start or {}, vectors=False))  # exact FMI names
    try:
        ex = slave.opened.md.defaultExperiment
        t0 = start_time if start_time is not None else (float(ex.startTime) if ex and ex.startTime else 0.0)
        t1 = stop_time if stop_time is not None else (float(ex.stopTime) if ex and ex.stopTime else t0 + 1.0)
        h = step_size if step_size is not None else (float(ex.stepSize) if ex and ex.stepSize else (t1 - t0) / 500)
        if not h > 0 or not t1 > t0:
            raise ScenarioError(
                f"simulate {fmu}: need step size > 0 and stop time > start time (got step {h}, start {t0}, stop {t1})"
            )
        if not (t1 - t0) / h < MAX_STEPS:
            raise ScenarioError(
                f"simulate {fmu}: {t1 - t0:g} s in steps of {h:g} s is more than {MAX_STEPS} steps, the most a run takes"
            )
        steps = math.ceil((t1 - t0) / h - 1e-9)  # cover the whole interval
        interval = 1 if output_interval is None else max(1, round(output_interval / h))
        system = System()
        system.add_slave(slave)
        refs = _output_refs(slave, outputs, fmu)
        if input_csv is not None:
            _add_inputs(system, slave, input_csv)
        alg = FixedStepAlgorithm(system, "jacobi", read=refs)
    except BaseException:
        slave.terminate()
        raise
    observers = [Recorder(out, refs, interval, bare_names=True), Progress(steps, Path(fmu).name, progress)]
    execution = Execution(alg, h, t0, observers)
    execution.run(steps)  # an FMU that asks to terminate ends it early, as in fmpy
    return {
        "steps": execution.n,
        "start_time": t0,
        "stop_time": execution.time,
        "step_size": h,
        "terminated": execution.terminated is not None,
    }


def _output_refs(slave: FmuSlave, outputs: list[str] | None, fmu: Path) -> list[VarRef]:
    variables = {v.name: v for v in slave.variables()}
    if outputs is None:
        return [VarRef("fmu", v.name) for v in variables.values() if v.causality == "output" and v.type != "string"]
    refs = []
    for name in outputs:
        if name not in variables:
            raise ScenarioError(f"FMU {fmu} has no variable {name!r} (--output)")
        refs.append(VarRef("fmu", name))
    return refs


def _add_inputs(system: System, slave: FmuSlave, path: Path) -> None:
    time, signals = read_input_csv(path)
    variables = {v.name: v for v in slave.variables()}
    groups: dict[str, dict[str, list[float]]] = {"linear": {}, "step": {}}
    for name, values in signals.items():
        var = variables.get(name)
        if var is None or var.causality not in ("input", "parameter"):
            raise ScenarioError(f"{path}: column {name!r} is not an input of FMU {slave.params.fmu}")
        if var.causality != "input":
            continue  # the cross-check files may list tunable parameters; they keep their start values
        groups["linear" if var.type == "real" else "step"][name] = values
    bad = nonfinite_row(time, {**groups["linear"], **groups["step"]})
    if bad is not None:  # named by its line, its row's index and time
        where, row = bad
        raise ScenarioError(f"{path}:{where[-1] + 2}: column {where[1] if len(where) > 2 else 'time'!r}: {row}")
    for kind, sig in groups.items():
        if not sig:
            continue
        name = f"input_{kind}"
        system.add_slave(Schedule(name, ScheduleParams(interpolation=kind, time=time, signals=sig)))
        for col in sig:
            system.connect(VarRef("fmu", col), VarRef(name, col))
