"""The figures of a sweep folder: the cases' learning curves over their seeds, and their ratio to random.

:func:`write_sweep_figures` reads ``DIR/sweep.json`` (:func:`read_sweep_json`), ``DIR/sweep.csv``
and each ``ok`` run's ``episodes.csv``, and writes into ``DIR/figures/``:

* ``learning_curves.png`` -- for each case (not a baseline), the paper's learning-curve value
  ``distance_per_step`` (start distance / steps) averaged over the episodes that start in each
  window of ``window`` steps, per run; the line is the median over the seeds, the band their range.
  Each baseline is a horizontal line at the median over its seeds of the mean over all its
  episodes.  More than :data:`SMALL_MULTIPLES` cases get one axes each (shared y);
* ``schemata.png`` -- for each case whose episodes log ``n_schemata`` (and ``n_killed``): the
  schemata alive and those killed at the end of each window of steps (the last count logged by
  then), median over the seeds and their range, as the paper's Figs. 10b-12b;
* ``ratio.png`` -- ``ratio_to_random`` (last fifth's ``distance_per_step`` over the random
  baseline's on the same seed) per case, a box over the seeds with each seed a point; left out
  when no run has a ratio.

A run folder without episodes is left out.  Matplotlib (Agg backend) is imported when drawing.
"""

from __future__ import annotations

import datetime
from pathlib import Path
from typing import Any

import numpy as np

from astrobaby.analysis.rundir import RunDirError, read_episodes, read_json_object

from .tables import read_sweep_csv

__all__ = ["FIGURES", "SMALL_MULTIPLES", "write_sweep_figures", "read_sweep_json", "window_means", "window_counts"]

#: file name -> one line saying what it shows (the sweep's report prints it under the figure)
FIGURES = {
    "learning_curves.png": "Learning curves: start distance / steps (the paper's learning-curve value, higher is "
    "better), mean per window of steps of each run; line: median over the seeds, band: lowest to highest seed. "
    "Horizontal lines: the baselines, median over their seeds of the mean over all episodes.",
    "schemata.png": "Schemata alive (left) and killed (right) at the end of each window of steps, the last count "
    "the episodes logged by then; line: median over the seeds, band: lowest to highest seed.",
    "ratio.png": "Last fifth's distance per step over the random baseline's on the same seed; box over the seeds "
    "(median, quartiles, whiskers to 1.5 IQR), points: the seeds; dashed line: as good as random.",
}
#: more cases than this get one axes each in learning_curves.png
SMALL_MULTIPLES = 6
_BASELINE_STYLE = {"random": "--", "time-optimal": ":", "lqr": "-."}


def read_sweep_json(folder: Path) -> dict[str, Any]:
    """``folder/sweep.json`` as a dict, with the keys the results side relies on checked."""
    path = Path(folder) / "sweep.json"
    sweep = read_json_object(path)
    window = sweep.get("window")
    if not isinstance(window, int) or isinstance(window, bool) or window < 1:
        raise RunDirError(f"{path}: window: must be an integer >= 1 (steps), got {window!r}")
    cases = sweep.get("cases")
    if not isinstance(cases, list):
        raise RunDirError(f"{path}: cases: must be a list, got {type(cases).__name__}")
    for i, c in enumerate(cases):
        if not isinstance(c, dict) or not isinstance(c.get("case"), str):
            raise RunDirError(f"{path}: cases[{i}]: must be an object with a string 'case'")
        if c.get("baseline") is not None and not isinstance(c["baseline"], str):
            raise RunDirError(f"{path}: cases[{i}].baseline: must be null or a string, got {c['baseline']!r}")
    return sweep


def window_means(episodes: dict[str, np.ndarray], window: int, n: int) -> np.ndarray:
    """Mean ``distance_per_step`` of the episodes starting in each of ``n`` windows of ``window`` steps.

    NaN for a window without an episode; episodes starting after the last window are left out.
    """
    dps = episodes["distance_per_step"]
    k = (episodes["start_step"] // window).astype(int)
    keep = np.isfinite(dps) & (k >= 0) & (k < n)
    sums = np.bincount(k[keep], weights=dps[keep], minlength=n)
    counts = np.bincount(k[keep], minlength=n)
    out = np.full(n, np.nan)
    np.divide(sums, counts, out=out, where=counts > 0)
    return out


def window_counts(episodes: dict[str, np.ndarray], column: str, window: int, n: int) -> np.ndarray:
    """The last ``column`` value logged by the end of each of ``n`` windows of ``window`` steps (an
    episode logs at its end); NaN before the first episode ends."""
    ends = episodes["start_step"] + episodes["steps"]
    last = np.searchsorted(ends, (np.arange(n) + 1) * window, side="right") - 1
    out = np.full(n, np.nan)
    known = last >= 0
    out[known] = episodes[column][last[known]]
    return out


def write_sweep_figures(folder: Path) -> list[Path]:
    """Write the figures of the sweep folder ``folder`` into ``folder/figures/``; returns the files written."""
    folder = Path(folder)
    sweep = read_sweep_json(folder)
    rows = read_sweep_csv(folder / "sweep.csv")
    out = folder / "figures"
    title = f"{sweep.get('name') or folder.name}, measured {_date(sweep.get('started'))}"
    written = []
    episodes = {c["case"]: _episodes_of(folder, rows, c["case"]) for c in sweep["cases"]}  # each run's read once
    curves, baselines = _curves(sweep, episodes)
    if curves:
        out.mkdir(exist_ok=True)
        written.append(_learning_curves(curves, baselines, sweep["window"], title, out / "learning_curves.png"))
    counts = _counts(sweep, episodes)
    if counts:
        out.mkdir(exist_ok=True)
        written.append(_schemata(counts, sweep["window"], title, out / "schemata.png"))
    ratios = _ratios(sweep, rows)
    if ratios:
        out.mkdir(exist_ok=True)
        written.append(_ratio(ratios, title, out / "ratio.png"))
    return written


def _date(started: Any) -> str:
    try:
        return datetime.datetime.fromisoformat(str(started)).date().isoformat()
    except ValueError:
        return str(started)


def _episodes_of(folder: Path, rows: list[dict[str, Any]], case: str) -> list[dict[str, np.ndarray]]:
    """The episodes of the case's ok runs that have episodes with ``distance_per_step``."""
    found = []
    for r in rows:
        if r["case"] != case or r.get("status") != "ok" or not r.get("run"):
            continue
        ep = read_episodes(folder / r["run"])
        if ep is not None and "distance_per_step" in ep and "start_step" in ep:
            found.append(ep)
    return found


def _curves(sweep: dict[str, Any], episodes: dict[str, list[dict[str, np.ndarray]]]):
    """Per case, the window means of each run (runs x windows); per baseline, its median mean
    (``episodes``: per case, those of its runs, :func:`_episodes_of`)."""
    window = sweep["window"]
    curves: dict[str, np.ndarray] = {}
    baselines: list[tuple[str, str, float]] = []
    for c in sweep["cases"]:
        runs = episodes[c["case"]]
        if not runs:
            continue
        if c.get("baseline"):
            means = [
                float(np.mean(v))
                for ep in runs
                if (v := ep["distance_per_step"][np.isfinite(ep["distance_per_step"])]).size
            ]
            if means:
                baselines.append((c["case"], c["baseline"], float(np.median(means))))
            continue
        steps = c.get("steps") if isinstance(c.get("steps"), int) else None
        last = max(float(ep["start_step"].max()) for ep in runs)
        n = -(-steps // window) if steps else int(last // window) + 1
        curves[c["case"]] = np.array([window_means(ep, window, n) for ep in runs])
    return curves, baselines


def _counts(sweep: dict[str, Any], episodes: dict[str, list[dict[str, np.ndarray]]]) -> dict[str, dict]:
    """Per case (not a baseline) whose episodes log ``n_schemata``: its runs' window counts (runs x
    windows) of ``n_schemata`` and, where logged, ``n_killed``."""
    window, out = sweep["window"], {}
    for c in sweep["cases"]:
        runs = [ep for ep in episodes[c["case"]] if "n_schemata" in ep and "steps" in ep]
        if c.get("baseline") or not runs:
            continue
        n = int(max(float((ep["start_step"] + ep["steps"]).max()) for ep in runs) // window) + 1
        out[c["case"]] = {
            column: np.array([window_counts(ep, column, window, n) for ep in runs])
            for column in ("n_schemata", "n_killed")
            if all(column in ep for ep in runs)
        }
    return out


def _schemata(counts: dict[str, dict[str, np.ndarray]], window: int, title: str, path: Path) -> Path:
    fig = _figure(11.0, 4.0)
    axes = fig.subplots(1, 2, sharex=True)
    for i, (case, columns) in enumerate(counts.items()):
        for ax, column in zip(axes, ("n_schemata", "n_killed")):
            if column in columns:
                _curve(ax, case, columns[column], window, f"C{i % 10}")
    for ax, what in zip(axes, ("schemata alive", "schemata killed")):
        ax.set(xlabel="step", ylabel=what)
        ax.set_ylim(bottom=0)
        ax.set_xlim(left=0)
        ax.grid(alpha=0.3)
    axes[1].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    fig.suptitle(f"{_plain(title)}: at the end of each {window}-step window", fontsize=10)
    fig.savefig(path)
    return path


def _across(c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Median, min and max over the runs (rows) of each window; NaN where no run has a value."""
    some = np.isfinite(c).any(axis=0)
    med, lo, hi = (np.full(c.shape[1], np.nan) for _ in range(3))
    med[some] = np.nanmedian(c[:, some], axis=0)
    lo[some] = np.nanmin(c[:, some], axis=0)
    hi[some] = np.nanmax(c[:, some], axis=0)
    return med, lo, hi


def _plain(text: str) -> str:
    """A label Matplotlib shows as written: no mathtext, not hidden from the legend by a leading '_'."""
    text = text.replace("$", r"\$")
    return " " + text if text.startswith("_") else text


def _figure(width: float, height: float):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)  # the Agg backend, without pyplot's global state
    return fig


_Y_LABEL = "start distance / steps (per step)"


def _learning_curves(curves, baselines, window: int, title: str, path: Path) -> Path:
    """All cases on one axes, the legend beside it; more than SMALL_MULTIPLES: one axes per case."""
    heading = f"{_plain(title)}: mean per {window}-step window"
    right = max(c.shape[1] for c in curves.values()) * window
    if len(curves) > SMALL_MULTIPLES:
        return _small_multiples(curves, baselines, window, right, heading, path)
    fig = _figure(9.0, 4.2)
    ax = fig.add_subplot()
    for i, (case, c) in enumerate(curves.items()):
        _curve(ax, case, c, window, f"C{i % 10}")
    _baselines(ax, baselines, right)
    ax.set(xlabel="step", ylabel=_Y_LABEL)
    ax.set_title(heading, fontsize=10)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)  # beside the data
    fig.savefig(path)
    return path


def _small_multiples(curves, baselines, window: int, right: float, heading: str, path: Path) -> Path:
    ncols = 3
    nrows = -(-len(curves) // ncols)
    fig = _figure(3.3 * ncols, 2.3 * nrows + 0.9)
    axes = fig.subplots(nrows, ncols, sharex=True, sharey=True, squeeze=False).ravel()
    for ax in axes[len(curves) :]:
        ax.set_visible(False)
    for ax, (case, c) in zip(axes, curves.items()):
        _curve(ax, case, c, window, "C0")
    for i, (ax, case) in enumerate(zip(axes, curves)):  # once every curve is in: the shared y fits them all
        _baselines(ax, baselines, right)
        ax.set_title(_plain(case), fontsize=9)
        ax.tick_params(labelsize=8)
        ax.xaxis.get_major_locator().set_params(nbins=4)
        if i + ncols >= len(curves):  # no axes below: the step axis is labelled here
            ax.tick_params(labelbottom=True)
            ax.set_xlabel("step", fontsize=9)
    fig.supylabel(_Y_LABEL, fontsize=10)
    fig.suptitle(heading, fontsize=10)
    if baselines:  # once for all axes, under them
        handles, labels = axes[0].get_legend_handles_labels()
        k = len(labels) - len(baselines)
        ncol = min(3, len(baselines))
        fig.legend(handles[k:], labels[k:], loc="outside lower center", ncols=ncol, fontsize=8, frameon=False)
    fig.savefig(path)
    return path


def _curve(ax, case: str, c: np.ndarray, window: int, colour: str) -> None:
    """The median over the runs (rows of ``c``) of each window, and their range as a band."""
    x = (np.arange(c.shape[1]) + 0.5) * window
    med, lo, hi = _across(c)
    ax.fill_between(x, lo, hi, color=colour, alpha=0.2, lw=0)
    label = f"{_plain(case)}: median, range over {len(c)} seed{'s' if len(c) != 1 else ''}"
    ax.plot(x, med, color=colour, lw=2, label=label)


def _baselines(ax, baselines, right: float) -> None:
    """Each baseline as a horizontal line; the axes from 0 (steps and distance per step)."""
    for j, (case, kind, value) in enumerate(baselines):
        label = f"{_plain(case if case == kind else f'{case} ({kind})')}: median over seeds"
        ax.axhline(value, color=f"0.{2 + 2 * (j % 3)}", lw=1.3, ls=_BASELINE_STYLE.get(kind, "--"), label=label)
    ax.set_ylim(bottom=0)
    ax.set_xlim(0, right)
    ax.grid(alpha=0.3)


def _ratios(sweep: dict[str, Any], rows: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    """Per case (not a baseline) with any, the finite ``ratio_to_random`` of its ok runs."""
    out = {}
    for c in sweep["cases"]:
        if c.get("baseline"):
            continue
        values = [r["ratio_to_random"] for r in rows if r["case"] == c["case"] and r.get("status") == "ok"]
        values = np.array([v for v in values if v is not None], dtype=float)
        values = values[np.isfinite(values)]
        if values.size:
            out[c["case"]] = values
    return out


def _ratio(ratios: dict[str, np.ndarray], title: str, path: Path) -> Path:
    names = [_plain(n) for n in ratios]
    slanted = len(names) > 4 or max(len(n) for n in names) > 12
    fig = _figure(max(5.0, 1.0 + 0.8 * len(names)), 4.2 + (0.8 if slanted else 0.0))
    ax = fig.add_subplot()
    positions = np.arange(1, len(ratios) + 1)
    data = list(ratios.values())
    ax.boxplot(data, positions=positions, widths=0.5, showfliers=False, medianprops={"color": "C1", "lw": 2})
    for pos, values in zip(positions, data):
        spread = np.linspace(-0.12, 0.12, values.size) if values.size > 1 else np.zeros(1)
        ax.plot(pos + spread, values, "o", ms=4, color="C0", alpha=0.8, zorder=3)
    ax.axhline(1.0, color="k", lw=1, ls="--")
    ax.text(1.01, 1.0, "random", transform=ax.get_yaxis_transform(), va="center", fontsize=8)  # right of the axes
    ax.set_xticks(positions, names, rotation=30 if slanted else 0, ha="right" if slanted else "center")
    top = max(float(v.max()) for v in data)
    ax.set_ylim(0, max(1.0, top) * 1.1)
    ax.set_ylabel("distance per step / random's (last fifth)")
    ax.set_title(f"{_plain(title)}\nover the random baseline, per seed", fontsize=9)
    ax.grid(alpha=0.3, axis="y")
    fig.savefig(path)
    return path
