"""analysis/phaseplane.py: the phase plane's legend keeps off the data, and its markers are the
size of the markers they stand for (issue 12, point 4)."""

import numpy as np
import pytest
from drawn import capture_saved, data_points, legend_box, legend_markers, legends

from astrobaby.analysis.attitude import Axis
from astrobaby.analysis.law import Law
from astrobaby.analysis.phaseplane import plot_phase_plane
from astrobaby.analysis.traces import Trace


def filled_trace(n: int = 4000) -> Trace:
    """States spread over the whole plane, e in [-3, 3] rad, de/dt in [-1.5, 1.5] rad/s, with
    commands of either sign and zero: every corner of the plot holds data."""
    rng = np.random.default_rng(12)
    axis = Axis("yaw", angle=2, body_axis=2, channel=1, bound=1.0, alpha_max=0.2)
    e, rate = rng.uniform(-3, 3, n), rng.uniform(-1.5, 1.5, n)
    u = rng.choice([-1.0, 0.0, 1.0], n)
    step = np.arange(n)
    return Trace(axis, step * 0.2, step, e, rate, u, np.ones(n), np.zeros(n, dtype=int), 0.2, True)


@pytest.fixture
def phase_plane(tmp_path, monkeypatch):
    saved = capture_saved(monkeypatch)
    trace = filled_trace()
    law = Law(lead=0.25, agreement=0.9, hysteresis=0.0, bound=1.0, map_x=np.zeros(0), map_y=np.zeros(0), switches=10)
    counts = plot_phase_plane(trace, np.ones(len(trace.e), dtype=bool), law, tmp_path / "pp.png", "yaw")
    assert counts["states"] == len(trace.e) and counts["switching points"] > 100
    (fig,) = saved
    return fig


def test_the_phase_planes_legend_covers_no_data(phase_plane):
    (legend,) = legends(phase_plane)
    (ax,) = phase_plane.axes
    box = legend_box(legend)
    pts = data_points(ax)
    assert len(pts) > 1000
    under = (pts[:, 0] >= box.x0) & (pts[:, 0] <= box.x1) & (pts[:, 1] >= box.y0) & (pts[:, 1] <= box.y1)
    assert not under.any(), f"the legend covers {np.count_nonzero(under)} of the plotted points"
    assert phase_plane.bbox.contains(box.x0, box.y0) and phase_plane.bbox.contains(box.x1, box.y1)
    assert len(legend.get_texts()) == 7  # three command signs, two switches, the curve, the line


def test_the_phase_planes_legend_markers_are_the_size_of_the_plotted_ones(phase_plane):
    (legend,) = legends(phase_plane)
    (ax,) = phase_plane.axes
    plotted = {line.get_label(): line for line in ax.lines}
    markers = legend_markers(legend)
    assert set(markers) == {"command > 0", "command < 0", "command 0", "switch to +", "switch to -"}
    for label in ("switch to +", "switch to -"):  # the switching points: as large as on the plot
        assert markers[label].get_markersize() == pytest.approx(plotted[label].get_markersize())
    largest = max(line.get_markersize() for line in ax.lines if line.get_marker() not in ("None", ""))
    for label in ("command > 0", "command < 0", "command 0"):  # the states' dots: legible, not larger
        assert 3 <= markers[label].get_markersize() <= largest
        assert (markers[label].get_alpha() or 1.0) == 1.0
