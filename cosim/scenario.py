"""Scenarios: a YAML file describing one co-simulation, validated completely
before anything runs.

::

    name: open_loop_slew
    seed: 1
    step: 0.01                       # communication step size, s
    stop: {time: 2.0}                # or {steps: 200}
    algorithm: gauss-seidel          # or jacobi
    order: [sched, robot]            # optional Gauss-Seidel order
    components:
      robot: {type: exudyn-robot, parameters: {mass: 10}, step_multiple: 1}
      sched: {type: schedule, parameters: {time: [0], signals: {u: [[0, 0, 0, 1]]}}}
    connections:
      - robot.thrust <- sched.u      # or element-wise: robot.thrust[0] <- sched.u[1]
    record: [robot.rotation, robot.position[0]]   # default: every output
    step_rejection: {min_step: 1e-4} # optional: roll back and halve discarded steps
    algebraic_loops: {iterate: true} # optional: iterate loops to a fixed point
    episodes:                        # optional: the paper's protocol
      component: robot
      reset: {start_position: {low: [-5, -5, -5], high: [5, 5, 5]}}
      reach: {signal: robot.distance, radius: 0.5}   # or {signal: p.x[0], target: 1, radius: 0.1, hold: 20}
      max_steps: 2000

Every error names the file, the line and the field:
``scenarios/x.yaml:7: components.robot.parameters.mass: Input should be greater than 0, got -3``.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import pydantic

from . import registry
from .algorithm import FixedStepAlgorithm, Options, topological_order
from .errors import AstrobabyError, ConnectionSpecError, ParameterError, ScenarioError, StepError
from .manipulators import Episodes, ResetRange
from .params import Params, first_error
from .permutation import Permutation, draw
from .system import System
from .variables import VarRef, parse_connection, parse_ref
from .yamlsrc import Lines, load, loads, where

__all__ = [
    "MAX_STEPS",
    "ScenarioSpec",
    "Scenario",
    "load_scenario",
    "scenario_from_text",
    "scenario_from_data",
    "component_seed",
]

Vector = float | list[float]

#: the most steps a run takes, and the bound of every count of steps in a scenario (a C ``int``)
MAX_STEPS = 2**31 - 1
Count = Annotated[int, pydantic.Field(gt=0, le=MAX_STEPS)]


class StopSpec(Params):
    time: pydantic.PositiveFloat | None = None
    steps: Count | None = None

    @pydantic.model_validator(mode="after")
    def _one(self) -> StopSpec:
        if (self.time is None) == (self.steps is None):
            raise ValueError("give exactly one of 'time' (s) or 'steps'")
        return self


class ComponentSpec(Params):
    type: str
    parameters: dict[str, Any] = {}
    step_multiple: Count = 1


class RejectionSpec(Params):
    min_step: pydantic.PositiveFloat


class LoopSpec(Params):
    iterate: bool = True
    tolerance: pydantic.PositiveFloat = 1e-10
    max_iterations: Count = 100


class RangeSpec(Params):
    low: Vector
    high: Vector


class ReachSpec(Params):
    signal: str
    radius: pydantic.PositiveFloat
    target: float | None = None  # reached when |signal - target| < radius (default: signal < radius)
    hold: Count = 1  # ... on this many consecutive steps


class LogSpec(Params):
    signal: str
    at: Literal["start", "end"] = "end"
    per_step: bool = False  # divide by the step size (a time in s -> a number of steps)


class EpisodesSpec(Params):
    component: str
    reset: dict[str, RangeSpec | Vector] = {}
    reach: ReachSpec | None = None
    max_steps: Count
    count: Count | None = None
    notify: list[str] = []  # components told of each new episode (their 'episode')
    log: dict[str, LogSpec | str] = {}  # extra episodes.csv columns: signal at start or end


class ScenarioSpec(Params):
    """The validated content of a scenario file."""

    name: str = pydantic.Field(pattern=r"^[\w.\-]+$")
    description: str = ""
    seed: int = 0
    step: pydantic.PositiveFloat
    start_time: float = 0.0
    stop: StopSpec
    algorithm: Literal["gauss-seidel", "jacobi"] = "gauss-seidel"
    order: list[str] | None = None
    components: dict[str, ComponentSpec] = pydantic.Field(min_length=1)
    connections: list[str] = []
    record: list[str] | None = None
    record_interval: Count = 1
    # steps between the run's records kept at an episode's end (with the knowledge), 0: every episode's end
    checkpoint_every: int = pydantic.Field(1000, ge=0, le=MAX_STEPS)
    episodes: EpisodesSpec | None = None
    step_rejection: RejectionSpec | None = None
    algebraic_loops: LoopSpec | None = None
    channel_permutation: int | None = None


def component_seed(seed: int, name: str) -> int:
    """The seed of component ``name`` derived from the scenario ``seed``."""
    return int(np.random.SeedSequence([seed & 0xFFFFFFFF, zlib.crc32(name.encode())]).generate_state(1)[0])


@dataclass
class Built:
    """What a scenario builds: the system, its algorithm, what to record, the manipulators, and the
    components that keep files of their own (``run_dir`` types, in the order of the scenario)."""

    system: System
    algorithm: FixedStepAlgorithm
    record: list[VarRef]
    episodes: Episodes | None
    steps: int
    permutations: dict
    keepers: list[str]


class Scenario:
    """A validated scenario file; :meth:`build` makes a runnable system from it."""

    def __init__(self, spec: ScenarioSpec, lines: Lines, path: Path | None):
        self.spec = spec
        self.lines = lines
        self.path = path

    def cleanup(self) -> None:
        """Remove what loading made on disk (nothing for a YAML scenario; see :mod:`astrobaby.cosim.ssp`)."""

    def error(self, path: tuple, message: str) -> ScenarioError:
        return ScenarioError(where(self.lines, path, message))

    def steps(self, override: int | None = None) -> int:
        """The number of steps of the run (``override``: ``--steps``), at most :data:`MAX_STEPS`, ending at a finite time."""
        spec, stop = self.spec, self.spec.stop
        if override is not None:
            if not 0 < override <= MAX_STEPS:
                raise ScenarioError(f"--steps must be in 1..{MAX_STEPS}, got {override}")
            n, at = override, None
        elif stop.steps is not None:
            n, at = stop.steps, ("stop", "steps")
        else:
            at = ("stop", "time")
            ratio = stop.time / spec.step
            if not ratio < MAX_STEPS + 0.5:
                raise self.error(
                    at, f"{stop.time} s in steps of {spec.step} s is more than {MAX_STEPS} steps, the most a run takes"
                )
            n = round(ratio)
            if n == 0 or abs(n * spec.step - stop.time) > 1e-9 * max(1.0, stop.time):
                raise self.error(at, f"{stop.time} s is not a whole number of steps of {spec.step} s")
        end = spec.start_time + n * spec.step
        if not math.isfinite(end):
            message = f"{n} steps of {spec.step} s from t={spec.start_time} end at t={end}, not a finite time"
            raise self.error(at, message) if at else ScenarioError(f"--steps {n}: {message}")
        return n

    def build(
        self, seed: int | None = None, steps: int | None = None, run_dir: Path | None = None, resume: Path | None = None
    ) -> Built:
        """Construct every component and connection (no slave is set up yet).

        ``run_dir`` (the results folder) and ``resume`` (an earlier run's folder
        to continue from, or None) go to the component types that registered
        with ``run_dir=True``; each takes what it needs from ``resume`` itself
        (see :mod:`astrobaby.cosim.slave`, "Results folder and resuming").
        """
        spec = self.spec
        seed = spec.seed if seed is None else seed
        if resume is not None and not Path(resume).is_dir():
            raise ScenarioError(f"--resume {resume}: no such folder")
        system = System()
        for name, comp in spec.components.items():
            system.add_slave(self._make(name, comp, seed, run_dir, resume))
        if resume is not None and not any(registry.info(c.type).run_dir for c in spec.components.values()):
            raise ScenarioError(f"--resume {resume}: no component of {spec.name} continues from an earlier run")
        connections = []
        for i, text in enumerate(spec.connections):
            try:
                connections.append(parse_connection(text))
            except ValueError as exc:
                raise self.error(("connections", i), str(exc)) from None
        order = self._order(system)
        permutations: dict[str, dict] = {}
        if spec.channel_permutation is not None:
            connections, order = self._permute(system, connections, order, spec.channel_permutation, permutations)
        for i, (dest, source) in enumerate(connections):
            try:
                system.connect(dest, source)
            except ConnectionSpecError as exc:
                raise self.error(("connections", min(i, len(spec.connections) - 1)), str(exc)) from None
        record = self._record(system)
        episodes = self._episodes(system, seed)
        read = record + (episodes.signals() if episodes else [])
        try:
            algorithm = FixedStepAlgorithm(system, spec.algorithm, order, read, self._options())
        except StepError as exc:
            raise self.error(("step_rejection",), str(exc)) from None
        keepers = [n for n, c in spec.components.items() if registry.info(c.type).run_dir]
        return Built(system, algorithm, record, episodes, self.steps(steps), permutations, keepers)

    def _permute(
        self, system: System, connections: list, order: list[str] | None, seed: int, out: dict
    ) -> tuple[list, list[str]]:
        """Route connections of permutable variables through :class:`Permutation` slaves."""
        rng = np.random.default_rng(component_seed(seed, "channel_permutation"))
        names = list(system.slaves)
        base = order or topological_order(names, {(s.component, d.component) for d, s in connections})
        rewired = []
        for dest, source in connections:
            for side, ref in (("in", dest), ("out", source)):
                comp = self.spec.components.get(ref.component)
                if comp is None or ref.variable not in registry.info(comp.type).permute:
                    continue
                if dest.index is not None or source.index is not None:
                    raise self.error(
                        ("channel_permutation",), f"{dest} <- {source}: only whole vectors can be permuted"
                    )
                var = system.variable(ref)
                pname = f"perm_{ref.component}_{ref.variable}"
                perm, sign = draw(rng, var.size)
                system.add_slave(Permutation(pname, perm, sign))
                out[f"{ref.component}.{ref.variable}"] = {"component": pname, "perm": perm, "sign": sign}
                at = base.index(ref.component)
                base.insert(at if side == "in" else at + 1, pname)
                rewired += [(VarRef(pname, "in"), source), (dest, VarRef(pname, "out"))]
                break
            else:
                rewired.append((dest, source))
        return rewired, base

    def _options(self) -> Options:
        spec = self.spec
        loops = spec.algebraic_loops
        return Options(
            multiples={n: c.step_multiple for n, c in spec.components.items()},
            min_step=spec.step_rejection.min_step if spec.step_rejection else None,
            iterate_loops=bool(loops and loops.iterate),
            loop_tolerance=loops.tolerance if loops else 1e-10,
            loop_iterations=loops.max_iterations if loops else 100,
        )

    def _make(self, name: str, comp: ComponentSpec, seed: int, run_dir: Path | None, resume: Path | None):
        where_ = ("components", name)
        try:
            kind = registry.info(comp.type)
        except ScenarioError as exc:
            raise self.error(where_ + ("type",), str(exc)) from None
        make = kind.factory
        params = dict(comp.parameters)
        if kind.seeded and "seed" not in params:
            params["seed"] = component_seed(seed, name)
        if kind.run_dir:
            params["run_dir"] = str(run_dir) if run_dir is not None else None
            params["resume"] = str(resume) if resume is not None else None
        base = self.path.parent if self.path is not None else Path.cwd()
        for key in registry.path_parameters(comp.type):
            if isinstance(params.get(key), str):
                params[key] = str(base / params[key])
        try:
            slave = make(name, params)
        except ParameterError as exc:
            if kind.run_dir and resume is not None and exc.path == ("resume",):
                raise ScenarioError(f"--resume {resume}: {exc.message}") from None  # not in the file
            raise self.error(where_ + ("parameters",) + exc.path, exc.message) from None
        except AstrobabyError as exc:
            raise self.error(where_, str(exc)) from None
        return slave

    def _ref(self, system: System, text: str, path: tuple) -> VarRef:
        try:
            return system.resolve(parse_ref(text))[1]
        except (ValueError, KeyError) as exc:
            raise self.error(path, exc.args[0]) from None

    def _record(self, system: System) -> list[VarRef]:
        if self.spec.record is None:
            return [
                VarRef(n, v.name)
                for n, s in system.slaves.items()
                for v in s.variables()
                if v.causality == "output" and v.type != "string"
            ]
        return [self._ref(system, text, ("record", i)) for i, text in enumerate(self.spec.record)]

    def _order(self, system: System) -> list[str] | None:
        order = self.spec.order
        if order is None:
            return None
        if sorted(order) != sorted(system.slaves):
            raise self.error(("order",), f"must list every component once: {sorted(system.slaves)}")
        return order

    def _episodes(self, system: System, seed: int) -> Episodes | None:
        ep = self.spec.episodes
        if ep is None:
            return None
        base = ("episodes",)
        if ep.component not in system.slaves:
            raise self.error(base + ("component",), f"no component called {ep.component!r}")
        ranges = {}
        for key, value in ep.reset.items():
            path = base + ("reset", key)
            ranges[key] = self._range(system, ep.component, key, value, path)
        reach = self._ref(system, ep.reach.signal, base + ("reach", "signal")) if ep.reach else None
        if reach is not None and (system.variable(reach).shape and reach.index is None):
            raise self.error(base + ("reach", "signal"), f"{reach} is a vector; name one element")
        radius = ep.reach.radius if ep.reach else 0.0
        for i, n in enumerate(ep.notify):
            if n not in system.slaves:
                raise self.error(base + ("notify", i), f"no component called {n!r}")
            if "episode" not in {v.name for v in system.slaves[n].variables()}:
                raise self.error(base + ("notify", i), f"{n} has no 'episode' parameter to be notified through")
        log = {}
        for col, item in ep.log.items():
            item = item if isinstance(item, LogSpec) else LogSpec(signal=item)
            ref = self._ref(system, item.signal, base + ("log", col))
            log[col] = (ref, item.at, item.per_step)
        return Episodes(
            ep.component,
            ranges,
            reach,
            radius,
            ep.max_steps,
            ep.count,
            component_seed(seed, "episodes"),
            notify=list(ep.notify),
            log=log,
            target=ep.reach.target if ep.reach else None,
            hold=ep.reach.hold if ep.reach else 1,
        )

    def _range(self, system: System, comp: str, key: str, value, path: tuple) -> ResetRange:
        try:
            var = system.variable(VarRef(comp, key))
        except KeyError as exc:
            raise self.error(path, exc.args[0]) from None
        if var.causality not in ("parameter", "input") and not var.resettable:
            raise self.error(path, f"{comp}.{key} is an {var.causality}; only parameters and start values can be reset")
        low, high = (value.low, value.high) if isinstance(value, RangeSpec) else (value, value)
        low, high = np.asarray(low, dtype=float), np.asarray(high, dtype=float)
        for arr in (low, high):
            if arr.shape != var.shape:
                raise self.error(path, f"shape {arr.shape} does not match {comp}.{key} of shape {var.shape}")
        if np.any(high < low):
            raise self.error(path, "high must be >= low")
        with np.errstate(over="ignore"):
            if not np.all(np.isfinite(high - low)):
                raise self.error(path, "high - low must be a finite number (a range a uniform draw can span)")
        return ResetRange(low, high, scalar=not var.shape)


def scenario_from_data(data: Any, lines: Lines, path: Path | None) -> Scenario:
    """A scenario from plain data (what a YAML file holds); errors are placed by ``lines``.

    ``path``: the file relative component paths are taken from (None: the working folder).
    """
    if not isinstance(data, dict):
        raise ScenarioError(f"{lines.where(())}: a scenario is a mapping of fields (name, step, components, ...)")
    try:
        spec = ScenarioSpec.model_validate(data)
    except pydantic.ValidationError as exc:
        msg, loc = first_error(exc, ScenarioSpec)
        raise ScenarioError(where(lines, loc, msg)) from None
    return Scenario(spec, lines, path)


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate the fields of a scenario file (components are built by ``build``)."""
    data, lines = load(path)
    return scenario_from_data(data, lines, Path(path))


def scenario_from_text(text: str, source: str = "<string>") -> Scenario:
    """As :func:`load_scenario`, from a string (tests, generated scenarios)."""
    data, lines = loads(text, source)
    return scenario_from_data(data, lines, None)
