"""The paper's stage 2 in the plane (issue 4): after the goal is passed, the finer level's
attitude commands are bang-bang -- read off a run with the analysis (analysis/bangbang.py), as
`astrobaby analyze` reads it."""

import re
from pathlib import Path

import numpy as np
from policies import with_learner

from astrobaby.analysis.attitude import robot_plant
from astrobaby.analysis.bangbang import attitude_levels, characterise
from astrobaby.analysis.runs import load_run
from astrobaby.analysis.traces import axis_trace
from astrobaby.cosim.cli import main

PLANAR = Path(__file__).resolve().parent.parent / "scenarios" / "beacon_planar.yaml"


#: the settings by which a finer level also acts where the plan calls its sub-goal met, set back to
#: learner v1's defaults over the plane's settings (preset plane-v1)
WITHOUT_FINE_INSIDE = (
    "preset: plane-v1",
    "perception: {context_change: false}",
    "decision: {typical_desired: null}",
    "decomposition: {mode: goal, pursue_met: false, others: random}",
    "attention: {focus: null}",
    "bootstrap: {per_level: false}",
)


def test_in_the_plane_the_attitude_level_commands_bang_bang_after_the_goal_is_passed(tmp_path):
    """beacon_planar.yaml without the options by which the finer level also acts inside the plan's
    band (the paper's stage 2: the finer level "creates some schemata that perform a Bang-Bang
    control"), seed 1, 12 000 steps: the goal was passed (stage 1), and over the last third of the
    episodes at least 90 % of the attitude level's non-zero commands sit at a bound (stage 2), while
    over all its channels the action set offers 5 levels, not 2.  With them (the scenario as
    shipped) the swing is smaller and 80-93 % of those commands sit at a bound (docs/notebook.md)."""
    text = re.sub(r"\n      preset: .*", "", PLANAR.read_text())
    scenario = tmp_path / "stage2.yaml"
    scenario.write_text(with_learner(text, *WITHOUT_FINE_INSIDE))
    out = tmp_path / "run"
    assert main(["run", str(scenario), "-o", str(out), "--steps", "12000", "--no-progress"]) == 0
    run = load_run(out)
    assert any(e["kind"] == "goal passed" for e in run.events)
    plant = robot_plant(run)
    (axis,) = plant.axes
    trace = axis_trace(run, plant, axis)
    levels = attitude_levels(run.events)
    late = trace.episode >= int(trace.episode.max() * 2 / 3)
    c = characterise(trace, levels, late)
    assert c.commands > 200, c
    assert c.saturated >= 0.9, c
    assert len(np.unique(np.round(trace.u, 6))) >= 3  # the bound is discovered, not imposed
