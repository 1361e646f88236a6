"""analysis/stagemarks.py: the stages' lines on ``stages_*.png`` (written by analysis/sections.py),
each visible and named when two or three stages fall on the same step (issue 12, point 4)."""

import numpy as np
import pytest
from drawn import capture_saved, drawn_over, hides, legends

from astrobaby.analysis.attitude import Axis
from astrobaby.analysis.bangbang import Characterisation
from astrobaby.analysis.sections import AxisResult, stages_section
from astrobaby.analysis.stages import Stages, Window
from astrobaby.analysis.traces import Trace


def axis_result(null_angle, bang_bang, oscillation_free) -> AxisResult:
    """Forty windows of 1000 steps on the pitch axis, with the stages at the given steps."""
    axis = Axis("pitch", angle=1, body_axis=1, channel=2, bound=1.0, alpha_max=0.2)
    n = 4
    trace = Trace(
        axis,
        np.zeros(n),
        np.arange(n),
        np.zeros(n),
        np.zeros(n),
        np.zeros(n),
        np.zeros(n),
        np.zeros(n, dtype=int),
        0.2,
        True,
    )
    rng = np.random.default_rng(3)
    series = [
        Window(
            1000 * k,
            Characterisation(
                1000, 200, float(rng.uniform(0.8, 1.0)), None, 1.0, 10, float(rng.uniform(0.01, 1.0)), 1.0
            ),
        )
        for k in range(40)
    ]
    stages = Stages(
        null_angle=null_angle,
        null_angle_feature="x1 = 0",
        bang_bang=bang_bang,
        oscillation_free=oscillation_free,
        oscillation_free_by="chatter",
        delta_feature=None,
    )
    return AxisResult(trace, np.ones(n, dtype=bool), series[0].stats, series, stages, None)


def stage_lines(ax):
    return [line for line in ax.lines if line.get_label().startswith("stage")]


def pixel_x(line) -> float:
    return float(line.get_transform().transform(line.get_xydata())[0, 0])


def draw(tmp_path, monkeypatch, steps):
    saved = capture_saved(monkeypatch)
    section = stages_section([axis_result(*steps)], True, 0.2, 0.05, tmp_path)
    assert section["figures"] == ["figures/stages_pitch.png"] and (tmp_path / "stages_pitch.png").exists()
    (fig,) = saved
    return fig


@pytest.mark.parametrize(
    "steps",
    [(6400, 8000, 8000), (8000, 8000, 8000), (7990, 8000, 8000), (8000, 8010, 30000)],
    ids=["stages 2 and 3 at one step", "all three at one step", "1 a pixel before 2 and 3", "2 a pixel after 1"],
)
def test_coinciding_stages_each_show_and_are_named(tmp_path, monkeypatch, steps):
    fig = draw(tmp_path, monkeypatch, steps)
    for ax in fig.axes:
        lines = stage_lines(ax)
        assert len(lines) == 3
        for i, a in enumerate(lines):
            for b in lines[i + 1 :]:
                if abs(pixel_x(a) - pixel_x(b)) < 2:  # on the same pixel column
                    top, below = drawn_over(ax, a, b)
                    assert not hides(top, below), f"{ax.get_ylabel()}: {top.get_label()!r} hides {below.get_label()!r}"
    (legend,) = legends(fig)
    texts = [t.get_text() for t in legend.get_texts()]
    for k, at in zip((1, 2, 3), steps):
        assert any(t.startswith(f"stage {k}") and f"{at}" in t for t in texts), texts


def test_stages_apart_are_solid_lines_and_unreached_ones_are_not_drawn(tmp_path, monkeypatch):
    fig = draw(tmp_path, monkeypatch, (6400, 20000, None))
    for ax in fig.axes:
        lines = stage_lines(ax)
        assert [line.get_linestyle() for line in lines] == ["-", "-"]
        assert [line.get_xdata()[0] for line in lines] == [6400, 20000]
    assert not stage_lines(draw(tmp_path, monkeypatch, (None, None, None)).axes[0])
