"""Per-run figures: the learning curve, the schemata over time, steps against the time-optimal.

The paper's "LEARNING CURVES" section: "The learning curves were built by
calculating the Euclidean distance between the vehicle and the goal in the
initial position and dividing it by the number of steps (time) used to achieve
it.  The second graph shows the number of schemata versus time" (Fig. 10-12).

:func:`write_run_figures` is registered in the ``astrobaby.results`` entry-point
group, so ``astrobaby run`` calls it after every run (``cosim`` does not import
this package).  For a run with episodes it writes into ``DIR/figures/``:

* ``learning_curve.png`` -- ``distance_per_step`` per episode (reached
  episodes filled, time-outs hollow) and its trailing moving average;
* ``schemata.png`` -- schemata created (dashed, over alive: the two coincide
  until a schema is killed), alive and killed at each episode's end against
  steps, with the kills of the knowledge base marked at their steps and the
  levels' creation as vertical lines (needs the ``n_schemata`` log column);
* ``steps_vs_optimal.png`` -- steps / ``t_optimal`` per episode, 1 being
  time-optimal (needs the ``t_optimal`` log column, in steps);
* ``trajectories.png`` -- the robot's paths in space (:mod:`~astrobaby.analysis.trajectories`;
  needs a recorded ``position``).

A run without episodes gets no figures.  Matplotlib with the Agg backend.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from . import trajectories
from .rundir import knowledge_bases, read_episodes

__all__ = ["write_run_figures", "moving_average", "learning_curve", "schemata", "steps_vs_optimal", "FIGURES"]

#: file name -> one line saying what it shows (the report prints it under the figure)
FIGURES = {
    "learning_curve.png": "Learning curve: start distance / steps per episode (the paper's Fig. 10a-12a); "
    "higher is better. Filled: beacon reached; hollow: time-out. Line: moving average.",
    "schemata.png": "Schemata vs steps (the paper's Fig. 10b-12b): created (dashed; on alive while none is "
    "killed), alive and killed at each episode's end; ticks: kills; dotted lines: levels created.",
    "steps_vs_optimal.png": "Steps per episode / time-optimal steps; 1 is time-optimal. Hollow: time-out "
    "(a lower bound of the ratio).",
    "trajectories.png": trajectories.CAPTION,
}


def moving_average(values: np.ndarray, window: int) -> np.ndarray:
    """Trailing mean over ``window`` values (fewer at the start): entry i averages ``values[max(0, i-window+1):i+1]``."""
    if window < 1:
        raise ValueError(f"window must be >= 1, got {window}")
    c = np.cumsum(np.insert(np.asarray(values, dtype=float), 0, 0.0))
    i = np.arange(1, len(values) + 1)
    lo = np.maximum(0, i - window)
    return (c[i] - c[lo]) / (i - lo)


def _window(n: int) -> int:
    return int(max(1, min(10, n // 5)))


def _figure():
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 4.0), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)  # the Agg backend, without pyplot's global state
    return fig, fig.add_subplot()


def _points(ax, x, y, reached, label):
    ok = reached > 0.5
    ax.plot(x[ok], y[ok], "o", ms=4, color="tab:blue", label=f"{label} (reached)")
    ax.plot(x[~ok], y[~ok], "o", ms=4, mfc="none", color="tab:gray", label=f"{label} (time-out)")


def learning_curve(ep: dict[str, np.ndarray], title: str, path: Path) -> Path:
    """``distance_per_step`` per episode with its moving average."""
    fig, ax = _figure()
    x, y = ep["episode"], ep["distance_per_step"]
    _points(ax, x, y, ep["reached"], "episode")
    w = _window(len(y))
    ax.plot(x, moving_average(y, w), "-", lw=2, color="tab:red", label=f"moving average ({w} episodes)")
    ax.set(xlabel="episode", ylabel="start distance / steps", title=f"{title}: learning curve")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(path)
    return path


def schemata(ep: dict[str, np.ndarray], kills: list[int], levels: list[int], title: str, path: Path) -> Path:
    """Schemata created, alive and killed against steps; kills and levels marked."""
    fig, ax = _figure()
    end = ep["start_step"] + ep["steps"]
    alive = ep["n_schemata"]
    killed = ep["n_killed"] if "n_killed" in ep else np.zeros_like(alive)
    # created = alive until a schema is killed: dashed and above alive, so both show where they coincide
    ax.plot(end, alive + killed, "--", lw=1.5, color="tab:blue", label="created", zorder=2.2)
    ax.plot(end, alive, "-", lw=2.5, color="tab:green", label="alive", zorder=2.1)
    ax.plot(end, killed, "-", color="tab:red", label="killed")
    if kills:
        ax.plot(
            kills, np.zeros(len(kills)), "|", ms=10, color="tab:red", alpha=0.4, label=f"kill events ({len(kills)})"
        )
    for i, s in enumerate(levels):
        ax.axvline(s, ls=":", color="k", lw=1, label="level created" if i == 0 else None)
    ax.set(xlabel="step", ylabel="schemata", title=f"{title}: number of schemata")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(path)
    return path


def steps_vs_optimal(ep: dict[str, np.ndarray], title: str, path: Path) -> Path:
    """steps / t_optimal per episode (log scale), with the time-optimal line at 1."""
    fig, ax = _figure()
    t_opt = ep["t_optimal"]
    ratio = np.where(t_opt > 0, ep["steps"] / np.where(t_opt > 0, t_opt, 1.0), np.nan)
    _points(ax, ep["episode"], ratio, ep["reached"], "episode")
    ax.axhline(1.0, color="k", lw=1, label="time-optimal")
    if np.isfinite(ratio).any() and np.nanmin(ratio) > 0:
        ax.set_yscale("log")
    ax.set(xlabel="episode", ylabel="steps / t_optimal", title=f"{title}: steps against the time-optimal")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.savefig(path)
    return path


def _kb_steps(run: Path) -> tuple[list[int], list[int]]:
    """Steps of the kill events and of the levels' creation, from the run's knowledge bases."""
    from astrobaby.controller.knowledge import KnowledgeBase

    kills, levels = [], []
    for path in knowledge_bases(run):
        kb = KnowledgeBase(path, fresh=False, read_only=True)
        try:
            kills += kb.event_steps("schema killed")
            levels += kb.event_steps("level created")
        finally:
            kb.close()
    return sorted(kills), sorted(set(levels))


def write_run_figures(run: Path, summary: dict[str, Any] | None = None) -> list[Path]:
    """Write the figures of a results folder into ``run/figures/``; returns the files written.

    Writes nothing (and returns ``[]``) for a run without episodes; a figure
    whose columns the run did not log is left out.
    """
    run = Path(run)
    ep = read_episodes(run)
    if ep is None:
        return []
    title = (summary or {}).get("scenario") or run.name
    out = run / "figures"
    out.mkdir(exist_ok=True)
    written = [learning_curve(ep, title, out / "learning_curve.png")]
    if "n_schemata" in ep:
        kills, levels = _kb_steps(run)
        written.append(schemata(ep, kills, levels, title, out / "schemata.png"))
    if "t_optimal" in ep:
        written.append(steps_vs_optimal(ep, title, out / "steps_vs_optimal.png"))
    signals = run / "signals.csv"
    step_size = (summary or {}).get("step_size")
    if step_size and signals.is_file():
        from .runs import read_csv

        data = read_csv(signals)
        end, steps = (summary or {}).get("end_time"), (summary or {}).get("steps")
        start = None if end is None or steps is None else end - steps * step_size  # a resumed run's signals start later
        if trajectories.plant_of(data) is not None and len(data["time"]):
            if trajectories.trajectories(data, ep, float(step_size), title, out / "trajectories.png", start):
                written.append(out / "trajectories.png")
    return written
