"""Frames of an environment's episode (``render_mode="rgb_array"``), drawn with Matplotlib's Agg canvas.

Matplotlib is imported when the first frame is drawn, and no pyplot state is used: each frame is a
figure of its own, drawn and dropped.

* :func:`path_frame` -- a plant with a ``position`` output (the Exudyn robot, the C plant FMU): the
  episode's path seen from above (x-y, m), its start, where it is now and the beacon (when the
  plant tells where it is).
* :func:`signal_frame` -- any other plant (an oscillator): each observation channel against time, and
  the goal's target.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["path_frame", "signal_frame", "SIZE"]

#: frame size in pixels (width, height)
SIZE = (480, 480)
_DPI = 96


def _figure():
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(SIZE[0] / _DPI, SIZE[1] / _DPI), dpi=_DPI)
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot()


def _pixels(fig) -> np.ndarray:
    fig.tight_layout()
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


def path_frame(positions: np.ndarray, beacon: np.ndarray | None, title: str) -> np.ndarray:
    """An RGB frame (uint8, height x width x 3) of a path, positions (n, 3) in m, seen from above."""
    fig, ax = _figure()
    xy = np.asarray(positions, dtype=float)[:, :2]
    ax.plot(xy[:, 0], xy[:, 1], color="tab:blue", lw=1.2, label="path")
    ax.plot(*xy[0], "o", color="tab:blue", mfc="white", label="start")
    ax.plot(*xy[-1], "o", color="tab:blue", label="now")
    points = [xy]
    if beacon is not None:
        b = np.asarray(beacon, dtype=float)[:2]
        ax.plot(*b, "*", color="tab:red", ms=14, label="beacon")
        points.append(b[None, :])
    span = np.concatenate(points)
    centre = (span.max(axis=0) + span.min(axis=0)) / 2
    half = max(1.0, float(np.max(span.max(axis=0) - span.min(axis=0))) / 2 * 1.15)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title, fontsize=10)
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    return _pixels(fig)


def signal_frame(
    times: Sequence[float], observations: np.ndarray, names: Sequence[str], target: float, title: str
) -> np.ndarray:
    """An RGB frame (uint8, height x width x 3) of each observation channel against time (s), and the goal's target."""
    fig, ax = _figure()
    obs = np.asarray(observations, dtype=float).reshape(len(times), -1)
    for k, name in enumerate(names):
        ax.plot(times, obs[:, k], lw=1.2, label=name)
    ax.axhline(target, color="0.3", ls="--", lw=1.0, label="target of goal")
    ax.set_xlabel("time (s)")
    ax.set_title(title, fontsize=10)
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    return _pixels(fig)
