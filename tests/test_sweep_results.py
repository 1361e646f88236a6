"""The results side of a sweep, from files only: sweep/tables.py (a run's figures), sweep/statistics.py
(summary.csv), sweep/figures.py (the PNGs) and analysis/sweep_report.py (the page), on a sweep folder
written by hand so that every expected number is computed here."""

import base64
import csv
import json
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from astrobaby.cosim.cli import main
from astrobaby.sweep.figures import SMALL_MULTIPLES, window_means, write_sweep_figures
from astrobaby.sweep.statistics import COLUMNS, median_interval, read_summary_csv, summarize, write_summary_csv
from astrobaby.sweep.tables import FIGURES, read_sweep_csv, run_figures, write_sweep_csv

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
PNG = re.compile(r'<img src="data:image/png;base64,([A-Za-z0-9+/=]+)"')
HOSTILE_CASE = "<script>alert(1)</script> $1 _x"  # and no mathtext in the figures
HOSTILE_ERROR = '<script>alert("boom")</script> & co'
EPISODES = ("episode", "start_step", "steps", "reached", "start_distance", "end_distance")
EPISODES += ("distance_per_step", "t_optimal", "n_schemata", "n_killed")


def write_run(run: Path, dps: list[float], schemata: int = 10, killed: int = 1, wall: float = 1.5) -> Path:
    """A results folder: 100-step episodes (even ones reached), ``dps`` as distance_per_step, t_optimal 50."""
    run.mkdir(parents=True)
    summary = {"scenario": "hand-made", "status": "ok", "wall_time_s": wall}
    summary["components"] = {"learner": {"schemata": schemata, "killed": killed}, "robot": {"mass": 2.0}}
    (run / "summary.json").write_text(json.dumps(summary))
    with open(run / "episodes.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(EPISODES)
        for i, v in enumerate(dps):
            w.writerow([i, 100 * i, 100, int(i % 2 == 0), 100 * v, 0.0, v, 50, schemata, killed])
    return run


def learner_dps(seed: int) -> list[float]:
    """0.01 s, 0.02 s, ..., 0.10 s: the last fifth (episodes 8, 9) averages 0.095 s."""
    return [0.01 * seed * (i + 1) for i in range(10)]


def row(folder: Path, case: str, baseline: str, seed: int, run: str, **extra) -> dict:
    figures = run_figures(folder / run) if (folder / run / "summary.json").exists() else dict.fromkeys(FIGURES)
    return {
        "case": case,
        "baseline": baseline,
        "seed": seed,
        **figures,
        "status": "ok",
        "run": run,
        "error": "",
    } | extra


def make_sweep(folder: Path) -> Path:
    """Cases `learner` (seeds 1-3) and HOSTILE_CASE (seed 1 ok, seed 2 failed), baselines `random` (seeds 1-3)
    and `lqr` (one run without episodes); ratio_to_random as the sweep computes it, over random's 0.01."""
    folder.mkdir()
    rows = []
    for s in (1, 2, 3):
        write_run(folder / f"runs/random/{s}", [0.01] * 10, schemata=0, killed=0, wall=0.5)
        write_run(folder / f"runs/learner/{s}", learner_dps(s), schemata=10 * s, killed=s, wall=1.5 * s)
    write_run(folder / "runs/evil/1", [0.05] * 10)
    write_run(folder / "runs/evil/2", [9.0] * 10, wall=99.0)  # a failed run's numbers: never in the summary
    (folder / "runs/lqr/1").mkdir(parents=True)
    (folder / "runs/lqr/1/summary.json").write_text('{"status": "ok", "wall_time_s": 0.1}')
    over = {"learner.threshold": 0.5}
    for s in (1, 2, 3):
        learner = row(folder, "learner", "", s, f"runs/learner/{s}", overrides=over)
        learner["ratio_to_random"] = learner["distance_per_step_last_fifth"] / 0.01
        rows += [learner, row(folder, "random", "random", s, f"runs/random/{s}")]
    evil = row(folder, HOSTILE_CASE, "", 1, "runs/evil/1", overrides=over)
    evil["ratio_to_random"] = 5.0
    failed = row(folder, HOSTILE_CASE, "", 2, "runs/evil/2", status="failed", error=HOSTILE_ERROR)
    rows += [evil, failed, row(folder, "lqr", "lqr", 1, "runs/lqr/1")]
    write_sweep_csv(folder / "sweep.csv", rows, ["learner.threshold"])
    case = {"scenario": "/abs/beacon.yaml", "overrides": {}, "steps": 1000, "random": None}
    cases = [
        case | {"case": "learner", "baseline": None, "overrides": over, "random": "random"},
        case | {"case": HOSTILE_CASE, "baseline": None, "random": "random"},
        case | {"case": "random", "baseline": "random"},
        case | {"case": "lqr", "baseline": "lqr"},
    ]
    sweep = {"name": "hand <made>", "sweep_file": "/abs/sweep.yaml", "started": "2026-05-01T10:00:00"}
    sweep |= {"finished": "2026-05-01T10:05:00", "seeds": [1, 2, 3], "steps": None, "window": 250, "workers": 2}
    sweep |= {"scheduler": "LocalCluster(2 workers)", "cases": cases}
    (folder / "sweep.json").write_text(json.dumps(sweep))
    return folder


@pytest.fixture(scope="module")
def sweep(tmp_path_factory) -> Path:
    folder = make_sweep(tmp_path_factory.mktemp("sweep") / "sweep")
    write_summary_csv(folder / "summary.csv", read_sweep_csv(folder / "sweep.csv"))
    write_sweep_figures(folder)
    return folder


def summary_of(sweep: Path) -> dict[tuple[str, str], dict]:
    return {(r["case"], r["figure"]): r for r in read_summary_csv(sweep / "summary.csv")}


# -- tables.run_figures ---------------------------------------------------------------------


def test_run_figures_are_over_the_last_fifth_of_the_episodes(tmp_path):
    run = write_run(tmp_path / "run", learner_dps(1), schemata=7, killed=2, wall=3.25)
    got = run_figures(run)
    assert got["episodes"] == 10
    assert got["distance_per_step_last_fifth"] == pytest.approx(0.095)  # episodes 8 and 9: 0.09, 0.10
    assert got["reached_last_fifth"] == 0.5  # episode 8 reached, 9 not
    assert got["steps_over_t_optimal"] == 2.0  # 100 steps / 50, of the reached one only
    assert (got["n_schemata"], got["n_killed"], got["wall_time_s"]) == (7.0, 2.0, 3.25)
    assert got["ratio_to_random"] is None
    assert got["spread_second_half"] == pytest.approx(np.std([0.06, 0.07, 0.08, 0.09, 0.10]))  # episodes 5-9
    assert got["relative_spread_second_half"] == pytest.approx(np.std([0.06, 0.07, 0.08, 0.09, 0.10]) / 0.08)
    assert got["schema_growth_last_quarter"] == 0.0  # 7 schemata throughout


def test_the_schema_count_s_growth_over_the_last_quarter_of_the_steps():
    from astrobaby.sweep.tables import growth_last_quarter

    ends = np.array([100.0, 300, 500, 700, 800, 1000])  # three quarters: 750, the last episode ending by then: 700
    assert growth_last_quarter(ends, np.array([5.0, 20, 50, 80, 90, 100])) == pytest.approx(100 / 80 - 1)
    assert growth_last_quarter(ends, np.array([0.0, 0, 0, 0, 3, 9])) is None  # no schema yet at 700
    assert growth_last_quarter(np.array([1000.0]), np.array([5.0])) is None  # no episode ended by 750


def test_steps_to_half_reach_ends_at_the_first_window_of_episodes_half_reached():
    from astrobaby.sweep.tables import steps_to_half_reach

    reached = np.array([0, 0, 1, 0, 1, 1, 0, 1], dtype=bool)
    steps = np.arange(1.0, 9.0)  # episode i took i + 1 steps
    assert steps_to_half_reach(reached, steps, window=4) == 1 + 2 + 3 + 4 + 5  # episodes 1-4 are the
    # first 4 of which 2 reached; the window ends with episode 4 (index 4)
    assert steps_to_half_reach(reached, steps, window=2) == 1 + 2 + 3
    assert steps_to_half_reach(np.zeros(8, dtype=bool), steps, window=4) is None
    assert steps_to_half_reach(reached[:3], steps[:3], window=4) is None  # fewer episodes than the window


def test_run_figures_of_a_run_without_episodes(tmp_path):
    run = write_run(tmp_path / "run", [])  # a header only: no episode finished
    got = run_figures(run)
    assert got["episodes"] == 0 and got["distance_per_step_last_fifth"] is None
    assert got["n_schemata"] == 10.0


# -- statistics: summary.csv ----------------------------------------------------------------


def test_summary_has_one_row_per_case_and_figure_in_order(sweep):
    with open(sweep / "summary.csv", newline="") as f:
        table = list(csv.reader(f))
    assert tuple(table[0]) == COLUMNS
    cases = list(dict.fromkeys(r[0] for r in table[1:]))
    assert cases == ["learner", "random", HOSTILE_CASE, "lqr"]  # first appearance in sweep.csv
    assert [r[2] for r in table[1:]] == list(FIGURES) * 4
    assert {r[0]: r[1] for r in table[1:]} == {"learner": "", "random": "random", HOSTILE_CASE: "", "lqr": "lqr"}


def test_summary_median_min_max_are_those_of_the_seeds(sweep):
    s = summary_of(sweep)
    dps = s["learner", "distance_per_step_last_fifth"]
    values = [np.mean(learner_dps(k)[8:]) for k in (1, 2, 3)]
    assert dps["n"] == 3
    assert (dps["median"], dps["min"], dps["max"]) == (np.median(values), min(values), max(values))
    ratio = s["learner", "ratio_to_random"]
    assert (ratio["median"], ratio["min"], ratio["max"]) == (values[1] / 0.01, values[0] / 0.01, values[2] / 0.01)
    wall = s["learner", "wall_time_s"]
    assert (wall["median"], wall["min"], wall["max"]) == (3.0, 1.5, 4.5)
    assert s["lqr", "distance_per_step_last_fifth"]["n"] == 0 and s["lqr", "wall_time_s"]["n"] == 1


def test_the_interval_brackets_the_median_and_is_reproducible(sweep, tmp_path):
    s = summary_of(sweep)
    for figure in ("distance_per_step_last_fifth", "ratio_to_random", "wall_time_s", "n_schemata"):
        r = s["learner", figure]
        assert r["min"] <= r["ci_low"] <= r["median"] <= r["ci_high"] <= r["max"], figure
    again = tmp_path / "summary.csv"
    write_summary_csv(again, read_sweep_csv(sweep / "sweep.csv"))
    assert again.read_bytes() == (sweep / "summary.csv").read_bytes()


def test_one_value_gives_no_interval_and_equal_values_their_own(sweep):
    s = summary_of(sweep)
    one = s[HOSTILE_CASE, "distance_per_step_last_fifth"]
    assert one["n"] == 1 and one["median"] == 0.05 and one["ci_low"] is None and one["ci_high"] is None
    equal = s["random", "distance_per_step_last_fifth"]
    assert (equal["n"], equal["ci_low"], equal["ci_high"]) == (3, 0.01, 0.01)
    assert median_interval(np.array([])) == (None, None)


def test_no_scipy_warning_leaks(sweep):
    rows = read_sweep_csv(sweep / "sweep.csv")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        summarize(rows)
        median_interval(np.array([2.0, 2.0]))
        median_interval(np.array([1.0, 2.0]))


def test_a_failed_run_is_left_out_of_the_statistics(sweep):
    s = summary_of(sweep)
    assert s[HOSTILE_CASE, "wall_time_s"]["n"] == 1 and s[HOSTILE_CASE, "wall_time_s"]["max"] == 1.5  # not 99
    assert s[HOSTILE_CASE, "distance_per_step_last_fifth"]["max"] == 0.05  # not 9


# -- figures --------------------------------------------------------------------------------


def test_window_means_group_episodes_by_their_start_step():
    ep = {
        "start_step": np.array([0.0, 100, 200, 300, 900, 1000]),
        "distance_per_step": np.array([1.0, 3, 5, np.nan, 7, 9]),
    }
    got = window_means(ep, 250, 4)  # windows [0, 250), [250, 500), [500, 750), [750, 1000)
    np.testing.assert_array_equal(got, [3.0, np.nan, np.nan, 7.0])


def test_window_counts_are_the_last_count_logged_by_each_window_s_end():
    from astrobaby.sweep.figures import window_counts

    ep = {"start_step": np.array([0.0, 300, 400, 900]), "steps": np.array([300.0, 100, 500, 100])}
    ep["n_schemata"] = np.array([2.0, 5, 8, 9])  # logged at the ends: 300, 400, 900, 1000
    got = window_counts(ep, "n_schemata", 250, 4)  # window ends 250, 500, 750, 1000
    np.testing.assert_array_equal(got, [np.nan, 5.0, 5.0, 9.0])


def test_the_figures_are_written_as_pngs(sweep):
    found = sorted(p.name for p in (sweep / "figures").iterdir())
    assert found == ["learning_curves.png", "ratio.png", "schemata.png"]
    for name in found:
        assert (sweep / "figures" / name).read_bytes()[:8] == PNG_MAGIC


def test_many_cases_get_small_multiples_and_no_ratio_no_ratio_figure(tmp_path):
    folder = tmp_path / "many"
    folder.mkdir()
    names = [f"case {k}" for k in range(SMALL_MULTIPLES + 1)]
    rows = [
        row(folder, n, "", 1, str(write_run(folder / f"runs/{k}/1", learner_dps(k + 1)).relative_to(folder)))
        for k, n in enumerate(names)
    ]
    write_sweep_csv(folder / "sweep.csv", rows, [])
    cases = [{"case": n, "baseline": None, "steps": 1000} for n in names]
    (folder / "sweep.json").write_text(
        json.dumps({"name": "many", "started": "2026-05-01T10:00:00", "window": 250, "cases": cases})
    )
    figures = folder / "figures"
    assert write_sweep_figures(folder) == [figures / "learning_curves.png", figures / "schemata.png"]


# -- the report page ------------------------------------------------------------------------


def test_astrobaby_report_writes_the_sweeps_page(sweep, capsys):
    (sweep / "runs/learner/1/report.html").write_text("<html></html>")
    assert main(["report", str(sweep)]) == 0
    assert capsys.readouterr().out.strip() == f"report -> {sweep / 'report.html'}"
    page = (sweep / "report.html").read_text(encoding="utf-8")
    assert "<h1>astrobaby sweep: hand &lt;made&gt;</h1>" in page
    for case in ("learner", "random", "lqr"):
        assert f"<td>{case}</td>" in page
    assert "<script" not in page and "&lt;script&gt;alert(1)&lt;/script&gt;" in page
    assert f'<span class="error">{"&lt;script&gt;alert(&quot;boom&quot;)&lt;/script&gt; &amp; co"}</span>' in page
    assert "<h2>Failed runs</h2>" in page and "1 of 9 runs did not finish" in page
    assert '<a href="runs/learner/1/report.html">runs/learner/1</a>' in page
    assert page.count("<a href=") == 1  # the other runs have no page to link to
    embedded = sorted(base64.b64decode(m) for m in PNG.findall(page))
    assert embedded == sorted(p.read_bytes() for p in (sweep / "figures").glob("*.png")) and len(embedded) == 3
    assert "<td>LocalCluster(2 workers)</td>" in page
    assert '<td class="num">0.19</td>' in page  # learner's median distance per step in the summary table


def test_a_folder_with_neither_summary_nor_sweep_is_one_line_and_exit_2(tmp_path, capsys):
    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("astrobaby: error: ") and err.count("\n") == 1
    assert "no summary.json" in err and "nor a sweep folder (no sweep.json" in err
    assert not (tmp_path / "report.html").exists()
