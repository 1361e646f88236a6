"""What a figure shows, read off its Matplotlib objects (not its pixels): the figures a call
saved, legend boxes against the data, and whether a line drawn over another hides it."""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.transforms import Bbox


def capture_saved(monkeypatch) -> list[Figure]:
    """Every Figure saved from now on (still saved to its file), in order."""
    saved: list[Figure] = []
    original = Figure.savefig

    def savefig(self, *args, **kwargs):
        saved.append(self)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", savefig)
    return saved


def legends(fig: Figure):
    """The figure's legends: its axes' and its own."""
    return [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None] + list(fig.legends)


def legend_box(legend) -> Bbox:
    """The legend's box in display coordinates (pixels)."""
    fig = legend.figure
    if not hasattr(fig.canvas, "get_renderer"):  # pyplot.close left a bare canvas
        FigureCanvasAgg(fig)
    fig.canvas.draw()
    return legend.get_window_extent(fig.canvas.get_renderer())


def data_points(ax) -> np.ndarray:
    """The display coordinates (pixels) of every vertex of the axes' lines that lies inside the axes."""
    pts = [line.get_transform().transform(line.get_xydata()) for line in ax.lines if line.get_visible()]
    pts = np.concatenate([p for p in pts if len(p)]) if pts else np.zeros((0, 2))
    box = ax.get_window_extent()
    inside = (pts[:, 0] >= box.x0) & (pts[:, 0] <= box.x1) & (pts[:, 1] >= box.y0) & (pts[:, 1] <= box.y1)
    return pts[np.isfinite(pts).all(axis=1) & inside]


def legend_markers(legend) -> dict[str, Line2D]:
    """label -> the legend's handle, for the entries that show a marker."""
    return {
        t.get_text(): h
        for t, h in zip(legend.get_texts(), legend.legend_handles)
        if isinstance(h, Line2D) and h.get_marker() not in (None, "None", "", " ")
    }


def _dashes(line: Line2D):
    """(offset, on-off sequence) in points; (0, None) for a solid line (Matplotlib keeps it private)."""
    offset, seq = line._dash_pattern
    return (float(offset), None if seq is None else tuple(float(s) for s in seq))


def hides(top: Line2D, below: Line2D) -> bool:
    """Whether ``top``, drawn over ``below`` along the same path, leaves nothing of it to see:
    a solid line at least as wide, or the same dashes at the same offset, at least as wide."""
    if not top.get_visible():
        return False
    if not below.get_visible():
        return True
    wide = top.get_linewidth() >= below.get_linewidth()
    (o_top, s_top), (o_below, s_below) = _dashes(top), _dashes(below)
    if s_top is None:
        return wide
    if s_below is None or s_top != s_below:
        return False
    return wide and np.isclose(o_top % sum(s_top), o_below % sum(s_below))


def drawn_over(ax, a: Line2D, b: Line2D) -> tuple[Line2D, Line2D]:
    """(top, below) of two lines of ``ax``: the higher zorder on top, then the one added later."""
    rank = {id(line): (line.get_zorder(), i) for i, line in enumerate(ax.lines)}
    return (a, b) if rank[id(a)] > rank[id(b)] else (b, a)


def line_labelled(ax, label: str) -> Line2D:
    (line,) = [ln for ln in ax.lines if ln.get_label() == label]
    return line
