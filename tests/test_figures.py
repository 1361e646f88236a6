"""analysis/figures.py: every `astrobaby run` with episodes writes its three figures, through the
``astrobaby.results`` entry points; runs without episodes write none; a failing writer costs nothing else."""

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from drawn import capture_saved, drawn_over, hides, line_labelled

from astrobaby.analysis import figures
from astrobaby.analysis.figures import moving_average, write_run_figures
from astrobaby.cosim.cli import main

ROOT = Path(__file__).resolve().parent.parent
THREE = ["figures/learning_curve.png", "figures/schemata.png", "figures/steps_vs_optimal.png"]


def tiny_scenario(tmp_path: Path, steps: int = 400, max_steps: int = 40) -> Path:
    """paper_plane_case3.yaml cut down: ``steps`` steps in episodes of at most ``max_steps``."""
    spec = yaml.safe_load((ROOT / "scenarios" / "paper_plane_case3.yaml").read_text())
    spec["stop"] = {"steps": steps}
    spec["episodes"]["max_steps"] = max_steps
    spec["components"]["learner"]["parameters"]["generalization"]["random_moves"] = 100
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


def png_pixels(path: Path) -> np.ndarray:
    import matplotlib.image

    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    return matplotlib.image.imread(path)


def test_a_run_with_episodes_writes_the_three_figures(tmp_path):
    out = tmp_path / "run"
    assert main(["run", str(tiny_scenario(tmp_path)), "-o", str(out), "--no-progress"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "ok" and summary["episodes"] >= 5
    assert summary["results"] == {"figures": THREE}
    for name in THREE:
        img = png_pixels(out / name)
        assert img.shape[0] >= 300 and img.shape[1] >= 600
        assert img[..., :3].std() > 0.05  # something is drawn, not a blank canvas


def test_a_run_without_episodes_writes_no_figures(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", str(ROOT / "scenarios" / "open_loop_slew.yaml"), "-o", str(out), "--no-progress"]) == 0
    assert not (out / "figures").exists()
    assert json.loads((out / "summary.json").read_text())["results"] == {"figures": []}
    assert "warning" not in capsys.readouterr().err


def test_a_failing_figure_writer_warns_on_one_line_and_keeps_the_results(tmp_path, capsys, monkeypatch):
    def broken(run, summary):
        raise RuntimeError("no canvas\ntoday")

    monkeypatch.setattr(figures, "write_run_figures", broken)
    out = tmp_path / "run"
    assert main(["run", str(tiny_scenario(tmp_path, steps=120)), "-o", str(out), "--no-progress"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        "astrobaby: warning: results writer figures (astrobaby.analysis.figures:write_run_figures) failed, "
        "its files are missing: RuntimeError: no canvas today"
    ]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "ok" and summary["results"] == {}
    assert (out / "episodes.csv").stat().st_size > 0 and (out / "signals.csv").stat().st_size > 0


def test_figures_that_need_a_column_the_run_did_not_log_are_left_out(tmp_path):
    (tmp_path / "episodes.csv").write_text(
        "episode,start_step,steps,reached,start_distance,end_distance,distance_per_step\n"
        "0,0,10,1,5.0,0.5,0.5\n1,10,20,0,4.0,6.0,0.2\n2,30,8,1,4.0,0.9,0.5\n"
    )
    written = write_run_figures(tmp_path, {"scenario": "hand-made"})
    assert written == [tmp_path / "figures" / "learning_curve.png"]
    png_pixels(written[0])


def test_a_header_only_episodes_csv_is_no_episodes(tmp_path):
    (tmp_path / "episodes.csv").write_text(
        "episode,start_step,steps,reached,start_distance,end_distance,distance_per_step\n"
    )
    assert write_run_figures(tmp_path, {}) == []
    assert not (tmp_path / "figures").exists()


def test_the_moving_average_is_the_trailing_mean():
    x = np.random.default_rng(4).normal(size=37)
    for w in (1, 3, 10, 50):
        expected = [x[max(0, i - w + 1) : i + 1].mean() for i in range(len(x))]
        np.testing.assert_allclose(moving_average(x, w), expected, rtol=1e-12)
    with pytest.raises(ValueError, match="window"):
        moving_average(x, 0)


def schemata_episodes(killed: list[int] | None) -> dict[str, np.ndarray]:
    """Ten episodes of 40 steps, the schemata growing; ``killed``: the n_killed column (None: not logged)."""
    ep = {
        "episode": np.arange(10),
        "start_step": np.arange(10) * 40,
        "steps": np.full(10, 40),
        "n_schemata": np.array([5, 20, 40, 55, 70, 80, 88, 95, 99, 100]),
    }
    if killed is not None:
        ep["n_killed"] = np.array(killed)
    return ep


@pytest.mark.parametrize("killed", [[0] * 10, None], ids=["nothing killed", "no n_killed column"])
def test_created_shows_over_alive_when_nothing_was_killed(tmp_path, monkeypatch, killed):
    saved = capture_saved(monkeypatch)
    figures.schemata(schemata_episodes(killed), [], [200], "t", tmp_path / "schemata.png")
    (fig,) = saved
    (ax,) = fig.axes
    created, alive = line_labelled(ax, "created"), line_labelled(ax, "alive")
    np.testing.assert_array_equal(created.get_xydata(), alive.get_xydata())  # they coincide
    top, below = drawn_over(ax, created, alive)
    assert not hides(top, below), f"{top.get_label()!r} hides {below.get_label()!r}"
    assert [t.get_text() for t in ax.get_legend().get_texts()][:3] == ["created", "alive", "killed"]


def test_created_and_alive_part_once_schemata_are_killed(tmp_path, monkeypatch):
    saved = capture_saved(monkeypatch)
    figures.schemata(schemata_episodes([0, 0, 2, 5, 5, 9, 9, 9, 12, 15]), [90, 130], [], "t", tmp_path / "s.png")
    (ax,) = saved[0].axes
    created, alive = line_labelled(ax, "created"), line_labelled(ax, "alive")
    assert (created.get_ydata() - alive.get_ydata()).tolist() == [0, 0, 2, 5, 5, 9, 9, 9, 12, 15]


def test_a_run_that_records_a_position_draws_the_recorded_paths(tmp_path):
    """beacon.yaml (3-D) for 1 500 steps, recording every step: ``figures/trajectories.png`` is written,
    and what it draws is the recorded data -- each path's line holds the positions of its episode's
    rows, the beacon's star the recorded beacon, the lower panel the angles; the first, a middle and
    the last episode."""
    from astrobaby.analysis import trajectories
    from astrobaby.analysis.runs import read_csv

    spec = yaml.safe_load((ROOT / "scenarios" / "beacon.yaml").read_text())
    spec["record_interval"] = 1
    spec["episodes"]["max_steps"] = 150
    path = tmp_path / "b.yaml"
    path.write_text(yaml.safe_dump(spec))
    out = tmp_path / "run"
    assert main(["run", str(path), "-o", str(out), "--steps", "1500", "--no-progress"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["results"] == {"figures": [*THREE, "figures/trajectories.png"]}
    assert png_pixels(out / "figures" / "trajectories.png")[..., :3].std() > 0.05
    signals, episodes = read_csv(out / "signals.csv"), read_csv(out / "episodes.csv")
    n = len(episodes["episode"])
    assert n >= 9
    fig = trajectories.trajectories(signals, episodes, 0.2, "t", tmp_path / "t.png")
    paths = [ax for ax in fig.axes if ax.name == "3d"]
    assert [ax.get_title().split(" (")[0] for ax in paths] == [f"episode {k}" for k in (0, n // 2, n - 1)]
    for ax, k in zip(paths, (0, n // 2, n - 1)):
        start, steps = int(episodes["start_step"][k]), int(episodes["steps"][k])
        rows = slice(start + 1, start + steps + 1) if k else slice(0, steps + 1)  # one row per step
        drawn = np.array(ax.lines[0].get_data_3d())
        recorded = np.array([signals[f"robot.position[{i}]"][rows] for i in range(3)])
        assert drawn.shape == recorded.shape and np.array_equal(drawn, recorded)
        star = np.array(ax.lines[3].get_data_3d())[:, 0]
        assert ax.lines[3].get_marker() == "*"
        assert np.array_equal(star, [signals[f"robot.beacon[{i}]"][rows][-1] for i in range(3)])
    below = [ax for ax in fig.axes if ax.name != "3d"]
    yaw = below[0].lines[0].get_ydata()
    assert np.array_equal(yaw, signals["robot.angles[0]"][0 : int(episodes["steps"][0]) + 1])


def test_the_nose_drawn_is_the_body_x_axis_of_the_recorded_rotation():
    """A quarter turn about z points the nose (+x) along +y; about y, along -z."""
    from astrobaby.analysis.trajectories import _noses

    q = np.pi / 2
    noses = _noses(np.array([[0.0, 0.0, 0.0], [0.0, 0.0, q], [0.0, q, 0.0]]))
    assert np.allclose(noses, [[1, 0, 0], [0, 1, 0], [0, 0, -1]])


def test_a_resumed_run_draws_the_paths_of_its_own_episodes(tmp_path):
    """A run resumed into another folder records from the step it resumed at: its figure draws the
    episodes whose rows it holds, each path its own rows (steps counted from the run's start)."""
    from astrobaby.analysis import trajectories
    from astrobaby.analysis.runs import read_csv

    first, second = tmp_path / "first", tmp_path / "second"
    args = ["run", str(ROOT / "scenarios" / "beacon.yaml"), "--steps", "1200", "--no-progress"]
    assert main([*args, "-o", str(first)]) == 0
    assert main([*args, "--resume", str(first), "-o", str(second)]) == 0
    summary = json.loads((second / "summary.json").read_text())
    assert "figures/trajectories.png" in summary["results"]["figures"]
    signals, episodes = read_csv(second / "signals.csv"), read_csv(second / "episodes.csv")
    fig = trajectories.trajectories(signals, episodes, 0.2, "t", tmp_path / "t.png", start_time=0.0)
    ax = [a for a in fig.axes if a.name == "3d"][0]
    k = int(np.flatnonzero(episodes["start_step"] + episodes["steps"] > 1200)[0])
    assert ax.get_title().startswith(f"episode {int(episodes['episode'][k])} ")
    step = np.rint(signals["time"] / 0.2).astype(int)
    start, n = int(episodes["start_step"][k]), int(episodes["steps"][k])
    rows = (step > start) & (step <= start + n)
    assert rows.sum() > 10
    assert np.array_equal(
        np.array(ax.lines[0].get_data_3d()), [signals[f"robot.position[{i}]"][rows] for i in range(3)]
    )
