"""The robot's traces (the paper's Figs. 7-9): paths in space of the first, a middle and a late episode.

The paper shows the robot's motion as it learns -- random moves, the spiral of the first baby
schemata, the marks of bang-bang control in the tail.  :func:`trajectories` draws, for three episodes
of a run, the recorded path in 3-D with the nose direction along it (the body +x axis, from the
recorded rotation vector) and the beacon marked, and under each path its angle errors against time.
It reads ``signals.csv`` as recorded (every ``record_interval`` steps) and needs the plant's
``position``; ``rotation``, ``beacon`` and ``angles`` are drawn where they were recorded.

:func:`~astrobaby.analysis.figures.write_run_figures` writes it as ``figures/trajectories.png`` for
every run with episodes whose signals hold a position.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["Path3", "plant_of", "episode_paths", "trajectories", "CAPTION"]

CAPTION = (
    "The robot's paths (the paper's Figs. 7-9): the first, a middle and the last episode, from its start "
    "(circle) to its end (square), equal scales; ticks: the nose direction; star: the beacon. Below: the "
    "angles to the beacon in body axes against time (the robot's angles[0] yaw, angles[1] pitch)."
)

_POSITION = re.compile(r"^(.+)\.position\[0\]$")


@dataclass(frozen=True)
class Path3:
    """One episode's recorded rows: ``time`` (s), ``position`` (rows, 3), ``nose`` (rows, 3; unit
    vectors, None when the rotation was not recorded), ``beacon`` (3, its last recorded position;
    None when not recorded) and ``angles`` (name -> values; empty when none were recorded)."""

    episode: int
    reached: bool
    time: np.ndarray
    position: np.ndarray
    nose: np.ndarray | None
    beacon: np.ndarray | None
    angles: dict[str, np.ndarray]


def plant_of(signals: dict[str, np.ndarray]) -> str | None:
    """The component whose ``position`` was recorded (all three elements), None when none was."""
    for name in signals:
        m = _POSITION.match(name)
        if m and all(f"{m[1]}.position[{k}]" in signals for k in (1, 2)):
            return m[1]
    return None


def _vector(signals: dict[str, np.ndarray], name: str) -> np.ndarray | None:
    cols = [f"{name}[{k}]" for k in range(3)]
    return np.column_stack([signals[c] for c in cols]) if all(c in signals for c in cols) else None


def _noses(rotvec: np.ndarray) -> np.ndarray:
    """The body +x axis in world coordinates for each rotation vector (body -> world, Rodrigues)."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_rotvec(rotvec).apply(np.array([1.0, 0.0, 0.0]))


def episode_paths(
    signals: dict[str, np.ndarray],
    episodes: dict[str, np.ndarray],
    step_size: float,
    chosen: list[int],
    start_time: float | None = None,
) -> list[Path3]:
    """The recorded rows of episodes ``chosen`` (indices into ``episodes.csv``).

    Row ``i`` of ``signals.csv`` is the state after step ``round((time_i - start_time) / step_size)``
    (``start_time``: the run's, default the first row's -- a resumed run's signals begin later); an
    episode starting at step ``s`` and lasting ``n`` steps owns the rows of steps ``s + 1 .. s + n``,
    and the first episode also the row of step 0 (its start; later episodes' reset states are not
    recorded).
    """
    plant = plant_of(signals)
    if plant is None:
        raise ValueError("signals.csv holds no position (a component's position[0..2])")
    time = signals["time"]
    steps = _steps(time, step_size, start_time)
    position = _vector(signals, f"{plant}.position")
    rotation = _vector(signals, f"{plant}.rotation")
    beacon = _vector(signals, f"{plant}.beacon")
    angle_names = [n for n in (f"{plant}.angles[0]", f"{plant}.angles[1]") if n in signals]
    out = []
    for k in chosen:
        s, n = int(episodes["start_step"][k]), int(episodes["steps"][k])
        owned = (steps > s) & (steps <= s + n)
        if s == 0:
            owned |= steps == 0
        rows = np.flatnonzero(owned)
        out.append(
            Path3(
                int(episodes["episode"][k]) if "episode" in episodes else k,
                bool(episodes["reached"][k] > 0.5) if "reached" in episodes else False,
                time[rows],
                position[rows],
                None if rotation is None else _noses(rotation[rows]),
                None if beacon is None or not len(rows) else beacon[rows[-1]],
                {name.split(".", 1)[1]: signals[name][rows] for name in angle_names},
            )
        )
    return out


def _steps(time: np.ndarray, step_size: float, start_time: float | None) -> np.ndarray:
    return np.rint((time - (time[0] if start_time is None else start_time)) / step_size).astype(int)


def _chosen(episodes: dict[str, np.ndarray], first_row: int) -> list[int]:
    """The first, the middle and the last episode of those the signals hold rows of (the row of step
    ``first_row`` is their first; fewer when there are fewer)."""
    held = np.flatnonzero(episodes["start_step"] + episodes["steps"] >= max(first_row, 1))
    return sorted({int(held[0]), int(held[len(held) // 2]), int(held[-1])}) if len(held) else []


def trajectories(
    signals: dict[str, np.ndarray],
    episodes: dict[str, np.ndarray],
    step_size: float,
    title: str,
    path: Path,
    start_time: float | None = None,
):
    """Draw the figure into ``path``; returns the matplotlib Figure (its artists hold the data drawn:
    each path's line is the first line of its 3-D axes), None when the signals hold no episode."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    chosen = _chosen(episodes, int(_steps(signals["time"][:1], step_size, start_time)[0]))
    if not chosen:
        return None
    paths = episode_paths(signals, episodes, step_size, chosen, start_time)
    fig = Figure(figsize=(4.0 * len(paths), 7.0), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(2, len(paths), height_ratios=[2.2, 1.0])
    for col, p in enumerate(paths):
        ax = fig.add_subplot(grid[0, col], projection="3d")
        x, y, z = p.position.T
        ax.plot(x, y, z, lw=1.0, color="tab:blue")
        if len(x):
            ax.plot([x[0]], [y[0]], [z[0]], "o", color="tab:green", ms=5)
            ax.plot([x[-1]], [y[-1]], [z[-1]], "s", color="tab:red", ms=5)
        points = [p.position]
        if p.beacon is not None:
            ax.plot([p.beacon[0]], [p.beacon[1]], [p.beacon[2]], "*", color="gold", mec="k", ms=14)
            points.append(p.beacon[None, :])
        every = max(1, len(x) // 25)
        cloud = np.vstack(points)
        span = max(float(np.ptp(cloud, axis=0).max()), 1e-6) if len(cloud) else 1.0
        if len(cloud):  # equal scales on the three axes: the path's shape as flown
            centre = (cloud.max(axis=0) + cloud.min(axis=0)) / 2
            for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
                setter(c - 0.55 * span, c + 0.55 * span)
            ax.set_box_aspect((1, 1, 1))
        if p.nose is not None and len(x):
            u, v, w = (p.nose[::every] * 0.06 * span).T
            ax.quiver(x[::every], y[::every], z[::every], u, v, w, color="tab:orange", lw=0.8)
        ax.set_xlabel("x (m)", fontsize=8)
        ax.set_ylabel("y (m)", fontsize=8)
        ax.set_zlabel("z (m)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.set_title(f"episode {p.episode} ({'reached' if p.reached else 'time-out'}, {len(x)} rows)", fontsize=9)
        low = fig.add_subplot(grid[1, col])
        for name, values in p.angles.items():
            low.plot(p.time - (p.time[0] if len(p.time) else 0.0), values, lw=0.9, label=name)
        low.axhline(0.0, color="k", lw=0.5)
        low.set_xlabel("time in the episode (s)", fontsize=8)
        low.set_ylabel("angles to the beacon (rad)", fontsize=8)
        low.tick_params(labelsize=7)
        if p.angles:
            low.legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.savefig(path)
    return fig
