"""Sweep files: cases, seeds, overrides and baselines, validated completely before anything runs.

::

    name: min_schemata                  # optional (default: the file's name)
    scenario: ../beacon.yaml            # the base scenario, relative to this file
    seeds: {from: 1, to: 10}            # or a list: [1, 2, 5]
    steps: 20000                        # optional: every run's steps (else the scenario's stop)
    grid:                               # every combination of these values
      components.learner.parameters.generalization.min_schemata: [1000, 3000]
      components.learner.parameters.generalization.fuzzy: [0.5, 0.7]
    zip:                                # varied together (lists of one length)
      episodes.max_steps: [300, 400]
      components.learner.parameters.bootstrap.hold: [1, 2]
    baselines: [random, time-optimal, lqr]
    controller: learner                 # the component a baseline replaces (default: the schema-learner)
    window: 2000                        # steps per window of the learning-curve figure

or named cases, each with its own scenario and overrides (grid and zip then apply to each)::

    cases:
      case1: {scenario: ../paper_plane_case1.yaml}
      case2: {scenario: ../paper_plane_case1.yaml, overrides: {components.learner.parameters.generalization.random_moves: 1000}}

An override names a scenario field by its dotted path (``[i]`` or ``.i`` for a list element); the
component it names must exist in the scenario, the fields on the way are made when the file leaves
them out (``components.d.parameters.start.h_max``), and the scenario's schema says whether they may
be there.  Each case's effective scenario is validated -- and its
components built -- like ``astrobaby validate`` does, and an error in an overridden value names the
line of the sweep file: ``sweeps/x.yaml:7: components.learner.parameters.generalization.fuzzy: Input should be
less than or equal to 1``.

Baselines run on the same seeds as the cases, so that each sees the same episode starts:
``random`` replaces the controller by the ``random-policy`` component type (the learner's
bootstrap alone, same name and seed); ``time-optimal`` and ``lqr`` by the baseline control laws of
:mod:`astrobaby.analysis.baselines` (they need an ``exudyn-robot``).  Cases whose baselines would
be the same scenario share one baseline case.

A case's name: its key under ``cases`` (or the scenario's name), then ``+path=value`` for each
grid or zip value (the last part of the path, unless two overrides end alike):
``beacon+min_schemata=1000+fuzzy=0.5``.
"""

from __future__ import annotations

import copy
import itertools
import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import pydantic
import yaml

from astrobaby.cosim import registry
from astrobaby.cosim.errors import ScenarioError
from astrobaby.cosim.params import Params, first_error
from astrobaby.cosim.scenario import Scenario, scenario_from_data
from astrobaby.cosim.yamlsrc import Lines, load, where

__all__ = ["Sweep", "Case", "Job", "load_sweep", "parse_seeds", "BASELINES"]

BASELINES = ("random", "time-optimal", "lqr")
_NAME = re.compile(r"[^\w.=+\-]")


class SeedRange(Params):
    from_: int = pydantic.Field(alias="from")
    to: int

    @pydantic.model_validator(mode="after")
    def _order(self) -> SeedRange:
        if self.to < self.from_:
            raise ValueError(f"'to' ({self.to}) is below 'from' ({self.from_})")
        return self


class CaseSpec(Params):
    scenario: str | None = None
    overrides: dict[str, Any] = {}


class SweepSpec(Params):
    """The validated content of a sweep file."""

    name: str | None = pydantic.Field(None, pattern=r"^[\w.\-]+$")
    description: str = ""
    scenario: str | None = None
    cases: dict[str, CaseSpec] | None = pydantic.Field(None, min_length=1)
    seeds: Annotated[list[int], pydantic.Field(min_length=1)]
    steps: pydantic.PositiveInt | None = None
    grid: dict[str, list[Any]] = {}
    zip: dict[str, list[Any]] = {}
    baselines: list[Literal["random", "time-optimal", "lqr"]] = []
    controller: str | None = None
    window: pydantic.PositiveInt | None = None

    @pydantic.field_validator("seeds", mode="before")
    @classmethod
    def _range(cls, value: Any) -> Any:
        """``{from: A, to: B}``: the seeds A to B, both included."""
        if isinstance(value, dict):
            r = SeedRange.model_validate(value)
            return list(range(r.from_, r.to + 1))
        return value


@dataclass
class Case:
    """One case: a scenario with its overrides (or a baseline of cases), run on every seed."""

    name: str
    scenario: Scenario  # the effective scenario (overrides applied), validated and built once
    data: dict[str, Any]  # its plain data
    source: Path  # the scenario file it comes from (relative component paths are taken from there)
    overrides: dict[str, Any] = field(default_factory=dict)
    baseline: str | None = None
    random: str | None = None  # the name of the random baseline case this case is compared with

    def steps(self, override: int | None) -> int:
        return self.scenario.steps(override)

    def run_text(self, seed: int, steps: int | None) -> str:
        """The YAML of one run of this case: its data with ``seed`` (and ``steps``) set and the components'
        file parameters made absolute, so that ``astrobaby run`` of that file alone gives the same run."""
        data = copy.deepcopy(self.data)
        data["seed"] = seed
        if steps is not None:
            data["stop"] = {"steps": steps}
        for name, comp in self.scenario.spec.components.items():
            params = data["components"][name].get("parameters") or {}
            for key in registry.path_parameters(comp.type):
                if isinstance(params.get(key), str):
                    params[key] = str(self.source.parent / params[key])
        return yaml.safe_dump(data, sort_keys=False, allow_unicode=True)


@dataclass(frozen=True)
class Job:
    """One run: a case on a seed, into ``folder`` (relative to the sweep's folder)."""

    case: str
    seed: int
    folder: str


@dataclass
class Sweep:
    """A validated sweep file: its cases (baselines last), seeds, and the runs they make."""

    path: Path
    name: str
    spec: SweepSpec
    cases: list[Case]
    seeds: list[int]
    override_paths: list[str]

    @property
    def steps(self) -> int | None:
        return self.spec.steps

    def case(self, name: str) -> Case:
        return next(c for c in self.cases if c.name == name)

    def jobs(self) -> list[Job]:
        """Every run, seed by seed (so that a sweep cut short has every case on its first seeds)."""
        return [Job(c.name, s, f"runs/{c.name}/{s}") for s in self.seeds for c in self.cases]

    def window(self) -> int:
        """Steps per learning-curve window: the file's, else a twentieth of the longest run."""
        if self.spec.window is not None:
            return self.spec.window
        return max(1, max(c.steps(self.steps) for c in self.cases) // 20)

    def cleanup(self) -> None:
        for c in self.cases:
            c.scenario.cleanup()


def parse_seeds(text: str) -> list[int]:
    """``--seeds``: ``A:B`` (A to B, both included), ``N``, or ``A,B,C``."""
    try:
        if ":" in text:
            a, b = (int(x) for x in text.split(":"))
            if b < a:
                raise ValueError
            return list(range(a, b + 1))
        seeds = [int(x) for x in text.split(",")]
        if len(set(seeds)) != len(seeds):
            raise ValueError
        return seeds
    except ValueError:
        raise ScenarioError(f"--seeds {text}: expected A:B (A <= B, both included), N or A,B,C (each once)") from None


# -- override paths -----------------------------------------------------------------


def parse_path(text: str) -> tuple:
    """``"episodes.reset.start_position.low[2]"`` -> ``("episodes", "reset", "start_position", "low", 2)``."""
    parts: list = []
    for segment in text.split("."):
        m = re.fullmatch(r"([^\[\]]*)((?:\[\d+\])*)", segment)
        if not m or (not m.group(1) and not m.group(2)):
            raise ValueError(f"{text!r} is not a dotted path (a.b.c, a.list[2])")
        if m.group(1):
            parts.append(int(m.group(1)) if m.group(1).isdigit() else m.group(1))
        parts += [int(i) for i in re.findall(r"\[(\d+)\]", m.group(2))]
    return tuple(parts)


def _set(data: Any, path: tuple, value: Any, dotted: str, scenario: str) -> None:
    """Set ``path`` in ``data``; every part but the last must exist."""
    node = data
    for i, part in enumerate(path):
        last = i == len(path) - 1
        here = ".".join(str(p) for p in path[:i]) or "the top level"
        if isinstance(node, dict):
            if last:
                node[part] = copy.deepcopy(value)
                return
            if part not in node:
                if path[:i] != ("components",):  # a field the file leaves out: the schema says if it may be there
                    node[part] = {}
                else:
                    known = ", ".join(str(k) for k in node) or "nothing"
                    raise ValueError(f"{scenario} has no component {part!r} (it has: {known})")
            node = node[part]
        elif isinstance(node, list):
            if not isinstance(part, int) or not 0 <= part < len(node):
                raise ValueError(f"{scenario}: {here} is a list of {len(node)}; {part!r} is not an index of it")
            if last:
                node[part] = copy.deepcopy(value)
                return
            node = node[part]
        else:
            raise ValueError(f"{scenario}: {here} is a value ({node!r}), it has no {part!r}")
    raise ValueError(f"{dotted!r}: an empty path")


class _Placed(Lines):
    """A scenario's line numbers, with the overridden fields placed at their lines in the sweep file."""

    def __init__(self, base: Lines, placed: dict[tuple, str]):
        super().__init__(base.source, {})
        self.base = base
        self.placed = placed

    def line(self, path: tuple) -> int | None:
        return self.base.line(path)

    def where(self, path: tuple) -> str:
        path = tuple(path)
        for n in range(len(path), 0, -1):
            if path[:n] in self.placed:
                return self.placed[path[:n]]
        if path and not self.base.holds(path):  # a field an override made (under it): the override's line
            made = [at for p, at in self.placed.items() if p[: len(path)] == path]
            if made:
                return made[0]
        return self.base.where(path)


# -- loading ------------------------------------------------------------------------


def load_sweep(path: str | Path, seeds: list[int] | None = None, steps: int | None = None) -> Sweep:
    """Read a sweep file, build every case (no run starts); :class:`ScenarioError` with file:line if bad.

    ``seeds``, ``steps``: instead of the file's (the command line's ``--seeds``, ``--steps``).
    """
    path = Path(path)
    raw, lines = load(path)
    if not isinstance(raw, dict):
        raise ScenarioError(
            f"{lines.where(())}: a sweep is a mapping of fields (scenario, seeds, grid, baselines, ...)"
        )
    try:
        spec = SweepSpec.model_validate(raw)
    except pydantic.ValidationError as exc:
        msg, loc = first_error(exc, SweepSpec)
        loc = tuple("from" if p == "from_" else p for p in loc)
        raise ScenarioError(where(lines, loc, msg)) from None
    if steps is not None:
        spec = spec.model_copy(update={"steps": steps})
    if seeds is None:
        seeds = spec.seeds
    if len(set(seeds)) != len(seeds):
        raise ScenarioError(where(lines, ("seeds",), "a seed is listed twice"))
    lengths = {len(v) for v in spec.zip.values()}
    if len(lengths) > 1:
        raise ScenarioError(where(lines, ("zip",), f"the lists must be of one length, got {sorted(lengths)}"))
    for key in ("grid", "zip"):
        for k, values in getattr(spec, key).items():
            if not values:
                raise ScenarioError(where(lines, (key, k), "needs at least one value"))
    if spec.cases is None and spec.scenario is None:
        raise ScenarioError(f"{lines.where(())}: name a 'scenario' (or 'cases', each with its scenario)")
    bases = spec.cases or {None: CaseSpec()}
    override_paths = list(dict.fromkeys([*(k for c in bases.values() for k in c.overrides), *spec.grid, *spec.zip]))
    if clash := sorted(set(spec.grid) & set(spec.zip)):
        raise ScenarioError(where(lines, ("zip", clash[0]), "is both in grid and in zip"))
    cases: list[Case] = []
    try:
        for base_name, base in bases.items():
            cases += _expand(path, lines, spec, base_name, base)
        cases += _baselines(path, lines, spec, cases)
        names = [c.name for c in cases]
        if dup := sorted({n for n in names if names.count(n) > 1}):
            raise ScenarioError(f"{path}: two cases are both named {dup[0]!r}; give the cases distinct names")
    except BaseException:
        for c in cases:
            c.scenario.cleanup()
        raise
    name = spec.name or path.stem
    return Sweep(path, name, spec, cases, seeds, override_paths)


def _expand(path: Path, lines: Lines, spec: SweepSpec, base_name: str | None, base: CaseSpec) -> list[Case]:
    """The cases of one base case: its overrides, then each grid combination and zip entry."""
    at = ("cases", base_name) if base_name is not None else ()
    scenario_text = base.scenario if base.scenario is not None else spec.scenario
    if scenario_text is None:
        raise ScenarioError(where(lines, at + ("scenario",), "names no scenario (and the sweep has none)"))
    source = (path.parent / scenario_text).resolve()
    scenario_at = lines.where(at + ("scenario",) if base.scenario is not None else ("scenario",))
    if not source.is_file():
        raise ScenarioError(f"{scenario_at}: scenario {scenario_text}: no such file")
    if source.suffix.lower() == ".ssp":
        raise ScenarioError(f"{scenario_at}: scenario {scenario_text}: a sweep runs YAML scenarios, not SSP")
    data, scenario_lines = load(source)
    if not isinstance(data, dict):
        raise ScenarioError(f"{source}: a scenario is a mapping of fields (name, step, components, ...)")
    fixed = [(k, v, lines.where(at + ("overrides", k))) for k, v in base.overrides.items()]
    grid = list(
        itertools.product(
            *[[(k, v, lines.where(("grid", k, i))) for i, v in enumerate(vs)] for k, vs in spec.grid.items()]
        )
    )
    zipped = (
        [
            [(k, vs[i], lines.where(("zip", k, i))) for k, vs in spec.zip.items()]
            for i in range(len(next(iter(spec.zip.values()))))
        ]
        if spec.zip
        else [[]]
    )
    varied_paths = [*spec.grid, *spec.zip]
    labels = _labels(varied_paths)
    cases = []
    for combo in grid:
        for entry in zipped:
            varied = [*combo, *entry]
            overrides = [*fixed, *varied]
            label = "+".join(f"{labels[k]}={_value_label(v)}" for k, v, _ in varied)
            first = base_name if base_name is not None else str(data.get("name", source.stem))
            name = _NAME.sub("_", "+".join(p for p in (first if (base_name or not varied) else "", label) if p))
            cases.append(_case(name, source, data, scenario_lines, overrides, spec.steps))
    return cases


def _labels(paths: list[str]) -> dict[str, str]:
    last = {p: str(parse_path(p)[-1]) if _parses(p) else p for p in paths}
    return {p: (last[p] if list(last.values()).count(last[p]) == 1 else p) for p in paths}


def _parses(text: str) -> bool:
    try:
        return bool(parse_path(text))
    except ValueError:
        return False


def _value_label(value: Any) -> str:
    return value if isinstance(value, str) else json.dumps(value, separators=(",", ":"))


def _case(
    name: str, source: Path, data: dict, scenario_lines: Lines, overrides: list[tuple], steps: int | None
) -> Case:
    data = copy.deepcopy(data)
    placed: dict[tuple, str] = {}
    for dotted, value, at in overrides:
        try:
            parts = parse_path(dotted)
            _set(data, parts, value, dotted, str(source))
        except ValueError as exc:
            raise ScenarioError(f"{at}: {dotted}: {exc}") from None
        placed[parts] = at
    scenario = _validated(data, _Placed(scenario_lines, placed), source, steps)
    return Case(name, scenario, data, source, overrides={d: v for d, v, _ in overrides})


def _validated(data: dict, lines: Lines, source: Path, steps: int | None) -> Scenario:
    """The scenario of ``data``, its components built (as ``astrobaby validate``); its steps checked."""
    scenario = scenario_from_data(data, lines, source)
    scenario.build(steps=steps)
    return scenario


def _controller(path: Path, lines: Lines, spec: SweepSpec, case: Case) -> str:
    comps = case.scenario.spec.components
    if spec.controller is not None:
        if spec.controller not in comps:
            raise ScenarioError(
                where(
                    lines,
                    ("controller",),
                    f"case {case.name} has no component {spec.controller!r} (it has: {', '.join(comps)})",
                )
            )
        return spec.controller
    learners = [n for n, c in comps.items() if c.type == "schema-learner"]
    if len(learners) != 1:
        raise ScenarioError(
            where(
                lines,
                ("baselines",),
                f"case {case.name} has {len(learners)} schema-learner components; "
                "say which one the baselines replace with 'controller:'",
            )
        )
    return learners[0]


def _baselines(path: Path, lines: Lines, spec: SweepSpec, cases: list[Case]) -> list[Case]:
    """The baseline cases: one per distinct baseline scenario (cases that share it, share it)."""
    out: list[Case] = []
    by_key: dict[tuple[str, str], Case] = {}
    wanted = list(dict.fromkeys(spec.baselines))
    for law in wanted:
        made: list[tuple[Case, Case]] = []
        for case in cases:
            i = spec.baselines.index(law)
            at = lines.where(("baselines", i))
            controller = _controller(path, lines, spec, case)
            data = _baseline_data(case, controller, law, at)
            same = {k: v for k, v in data.items() if k not in ("name", "description")}
            key = (law, json.dumps(same, sort_keys=True, default=str))
            if key not in by_key:
                where_ = Lines(f"{at} (the {law} baseline of case {case.name})", {})
                scenario = _validated(data, where_, case.source, spec.steps)
                by_key[key] = Case(law, scenario, data, case.source, baseline=law)
                made.append((case, by_key[key]))
            if law == "random":
                case.random = key
        distinct = [b for _, b in made]
        if len(distinct) > 1:
            for case, b in made:
                b.name = f"{law}-{case.name}"
        out += distinct
    for case in cases:
        if case.random is not None:
            case.random = next(b.name for k, b in by_key.items() if k == case.random)
    return out


def _baseline_data(case: Case, controller: str, law: str, at: str) -> dict[str, Any]:
    data = copy.deepcopy(case.data)
    comp = data["components"][controller]
    if law == "random":
        if comp.get("type") != "schema-learner":
            raise ScenarioError(
                f"{at}: random replaces a schema-learner by its bootstrap; {controller} of case {case.name} "
                f"is of type {comp.get('type')}"
            )
        from astrobaby.controller.random_policy import bootstrap_parameters

        params = bootstrap_parameters(comp.get("parameters") or {})
        data["components"][controller] = {**comp, "type": "random-policy", "parameters": params}
        return data
    from astrobaby.analysis.attitude import scenario_plant
    from astrobaby.analysis.baseline_runs import baseline_scenario_data

    plant = scenario_plant(case.scenario)
    if plant is None or not plant.axes:
        raise ScenarioError(f"{at}: {law} needs an exudyn-robot with attitude axes; case {case.name} has none")
    return baseline_scenario_data(data, case.scenario.spec.step, plant, law, None, controller)
