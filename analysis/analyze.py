"""``astrobaby analyze DIR``: the control-theoretic analysis of a run's learned law.

Reads the run's files (``summary.json``, the scenario it names,
``signals.csv``, ``episodes.csv``, ``kb.sqlite``) and writes
``DIR/analysis.json`` and ``DIR/figures/*.png``; the baselines' runs go to
``DIR/baselines/<law>/``.  ``analysis.json``::

    {"run": DIR, "sections": [{"id": str, "title": str, "text": str,
                               "table": {name: value} or [{column: value}, ...],
                               "figures": ["figures/NAME.png", ...]}, ...]}

Sections: ``run``, ``stages``, ``bangbang``, ``describing_function``,
``phase_plane``, ``baselines``.  A run without a learner, without episodes or
without the signals an analysis needs gives those sections with a text saying
why and empty tables; a folder that is not a run is an error (one line, exit 2).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from astrobaby.cosim.params import validate
from astrobaby.cosim.variables import parse_connection
from astrobaby.plant.parameters import RobotParams, sensor_groups

from .attitude import Axis, Plant, robot_plant
from .bangbang import attitude_levels, characterise, stage3_levels
from .describing import Loop
from .law import fit_law
from .runs import Run, RunError, load_run
from .sections import (
    AxisResult,
    bangbang_section,
    baselines_section,
    describing_section,
    phase_plane_section,
    section,
    stages_section,
)
from .stages import SETTLING_EPISODES, Settling, detect, first_event, settling, windows
from .traces import axis_trace, learner_name

__all__ = ["analyze", "Options", "stage3_settling"]


def cmd_analyze(args: argparse.Namespace) -> int:
    opts = Options(
        args.episodes, not args.no_baselines, args.late, args.window, args.chatter_threshold, not args.no_progress
    )
    out = analyze(args.dir, opts)
    print(f"analysis of {args.dir}: {len(out['sections'])} sections -> {args.dir / 'analysis.json'}")
    return 0


class Options:
    """What ``analyze`` may be told (checked: each bad value is a one-line error)."""

    def __init__(
        self,
        episodes: int = 20,
        baselines: bool = True,
        late: float = 1 / 3,
        window: int = 1000,
        chatter_threshold: float = 0.05,
        progress: bool = True,
    ):
        if episodes < 1:
            raise RunError(f"--episodes must be >= 1, got {episodes}")
        if not 0 < late <= 1:
            raise RunError(f"--late must be in (0, 1], got {late}")
        if window < 1:
            raise RunError(f"--window must be >= 1 step, got {window}")
        if not chatter_threshold > 0:
            raise RunError(f"--chatter-threshold must be > 0 rad, got {chatter_threshold}")
        self.episodes, self.baselines, self.late, self.window = episodes, baselines, late, window
        self.chatter_threshold, self.progress = chatter_threshold, progress


def _json(x):
    """Plain JSON values: numbers (NaN/inf -> null), strings, null, lists, dicts."""
    if isinstance(x, dict):
        return {str(k): _json(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json(v) for v in x]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    if x is None or isinstance(x, str):
        return x
    return str(x)


def _delay_steps(run: Run, plant: Plant, controller: str | None) -> int:
    """Whole steps the controller sees the plant late: 0 when it steps before the plant (Gauss-Seidel)."""
    order = run.summary.get("order") or []
    if (
        controller
        and run.summary.get("algorithm", "gauss-seidel") == "gauss-seidel"
        and controller in order
        and plant.name in order
        and order.index(controller) < order.index(plant.name)
    ):
        return 0
    return 1


def _late_rows(trace, run: Run, late: float) -> tuple[np.ndarray, int]:
    """Rows of the late episodes (the last ``late`` of them; without episodes, of the rows)."""
    n = 0 if run.episodes is None else len(run.episodes.get("episode", []))
    if n:
        first = min(n - 1, int(math.floor(n * (1 - late))))
        return trace.episode >= first, first
    return np.arange(len(trace.e)) >= int(len(trace.e) * (1 - late)), 0


def _angle_channel(run: Run, plant: Plant, learner: str | None, axis: Axis) -> int | None:
    """The learner's percept channel that carries ``axis``'s angle (``robot.angles[k]``, connected
    itself or within ``robot.sensors``; through the run's ``channel_permutation``), or None."""
    if learner is None:
        return None
    params = validate(RobotParams, run.scenario.spec.components[plant.name].parameters)
    sensors = [f"{g.name}[{k}]" for g in sensor_groups(params.sensors) for k in range(g.size)]
    angle = f"angles[{axis.angle}]"
    perm = ((run.summary.get("channel_permutation") or {}).get(f"{learner}.percept") or {}).get("perm")
    for text in run.scenario.spec.connections:
        dest, src = parse_connection(text)
        if (dest.component, dest.variable, src.component) != (learner, "percept", plant.name):
            continue
        if src.variable == "angles":
            k = axis.angle
        elif src.variable == "sensors" and angle in sensors:
            k = sensors.index(angle)
        else:
            continue
        if src.index is not None or dest.index is not None:  # one element: percept[j] <- robot.x[k]
            if src.index == k and dest.index is not None:
                return dest.index
            continue
        return perm.index(k) if perm else k  # permuted: percept[j] = sign[j] * source[perm[j]]
    return None


def _axis_results(run: Run, plant: Plant, opts: Options) -> tuple[list[AxisResult], list[str], int]:
    results, missing, first = [], [], 0
    levels, stage3 = attitude_levels(run.events), stage3_levels(run.events)
    learner = learner_name(run)
    for axis in plant.axes:
        trace = axis_trace(run, plant, axis)
        if trace is None:
            missing.append(f"{plant.name}.angles[{axis.angle}] / {plant.name}.thrust[{axis.channel}]")
            continue
        late, first = _late_rows(trace, run, opts.late)
        series = windows(trace, run.events, opts.window)
        stages = detect(
            run.events, series, threshold=opts.chatter_threshold, channel=_angle_channel(run, plant, learner, axis)
        )
        settled = None if stages.level_formed is None else settling(trace, stages.level_formed)
        results.append(
            AxisResult(
                trace,
                late,
                characterise(trace, levels, late, stage3),
                series,
                stages,
                fit_law(trace, levels, late),
                settled,
            )
        )
    return results, missing, first


def stage3_settling(path: Path, episodes: int = SETTLING_EPISODES) -> list[Settling]:
    """What stage 3's level changed on each axis of the run in ``path`` where it formed
    (:func:`~astrobaby.analysis.stages.settling`): the figures a sweep reports of it."""
    run = load_run(Path(path))
    plant = robot_plant(run)
    learner = learner_name(run)
    out = []
    for axis in plant.axes:
        trace = axis_trace(run, plant, axis)
        if trace is None:
            continue
        formed = first_event(run.events, ("bang-bang goal passed",), channel=_angle_channel(run, plant, learner, axis))
        found = None if formed is None else settling(trace, int(formed["step"]), episodes)
        if found is not None:
            out.append(found)
    return out


def analyze(path: Path, opts: Options | None = None) -> dict:
    """Analyse the run in ``path``; writes ``analysis.json`` and the figures, returns the document."""
    opts = opts or Options()
    path = Path(path)
    run = load_run(path)
    plant = robot_plant(run)
    learner = learner_name(run)
    figures = path / "figures"
    figures.mkdir(exist_ok=True)
    results, missing, late_first = _axis_results(run, plant, opts)
    d = _delay_steps(run, plant, learner)
    loops = {
        a.name: Loop(a.alpha_max, (d + 0.5) * run.step, r.law.lead if r.law else 0.0, math.pi / run.step)
        for a in plant.axes
        for r in results
        if r.trace.axis == a
    }
    note = ""
    if missing:
        note += f"signals.csv does not record {', '.join(missing)}, so that axis is not analysed. "
    if run.signals is not None and not run.record_interval == 1:
        note += (
            f"The run records every {run.record_interval} steps: commands are paired with the state of the "
            "same row and the switching rate only counts the recorded changes. "
        )
    if run.episodes is None:
        note += "The run has no episodes: the late rows are the last part of the run. "
    overview = {
        "scenario": run.summary.get("scenario"),
        "scenario file": str(run.scenario.path),
        "seed": run.summary.get("seed"),
        "steps": run.summary.get("steps"),
        "control step (s)": run.step,
        "episodes": None if run.episodes is None else len(run.episodes.get("episode", [])),
        "learner": learner,
        "robot": plant.name,
        "axes": ", ".join(f"{a.name} (thrust[{a.channel}], alpha_max {a.alpha_max:.4g} rad/s^2)" for a in plant.axes),
        "delay model": f"zero-order hold + {d} step(s): {(d + 0.5) * run.step:.3g} s",
        "late episodes from": late_first,
    }
    sections = [
        section(
            "run",
            "What was analysed",
            "The run, its robot's attitude axes linearised from the "
            "plant parameters of the scenario (e'' = -alpha_max u), and the delay the control step "
            "adds; the late episodes are the ones the bang-bang, describing-function and phase-plane "
            "sections look at.",
            overview,
        ),
        stages_section(results, learner is not None, run.step, opts.chatter_threshold, figures),
        bangbang_section(results, note, figures),
        describing_section(results, loops, note, figures, run.step, d),
        phase_plane_section(results, figures, note),
        _baselines(run, plant, learner, late_first, opts, figures),
    ]
    doc = _json({"run": str(path), "sections": sections})
    (path / "analysis.json").write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    return doc


def _baselines(run: Run, plant: Plant, learner: str | None, late_first: int, opts: Options, figures: Path) -> dict:
    from .baseline_runs import run_baselines

    reason = None
    if not opts.baselines:
        reason = "not asked for (--no-baselines)"
    elif run.scenario.spec.episodes is None:
        reason = "the scenario has no episodes, so there is no time to goal"
    elif not plant.axes:
        reason = "the robot has no attitude couple"
    if reason is not None:
        return baselines_section(None, {}, 0, figures, reason)
    results = run_baselines(run, plant, opts.episodes, learner, opts.progress)
    return baselines_section(run.episodes if learner else None, results, late_first, figures, None)
