"""The README's learning figure: scenarios/beacon.yaml for seeds 1-9, and a random policy on the same seeds.

Each run is ``astrobaby run scenarios/beacon.yaml --seed N`` (40 000 steps). The random policy is the
same scenario with ``calibration_steps: 1000000000`` -- the learner never ends its calibration, so it
only ever gives the bootstrap's random signal -- written to a temporary copy of the YAML. For each run
the paper's learning-curve value, ``distance_per_step`` (start distance / steps of an episode), is
averaged over the episodes that start in each window of 2 000 steps; the figure shows, per window, the
median over the seeds and the range (lowest to highest seed).

Writes ``docs/figures/learning_curves.png`` and ``docs/figures/learning_curves.csv`` (the windows'
median, minimum and maximum for both policies, and per seed the last fifth's figures the README's
table reports; the first line is the date measured)::

    nice -n 19 python docs/figures/learning_curves.py --runs /tmp/lc   # 18 runs, ~15 min on 2 cores
    python docs/figures/learning_curves.py --runs /tmp/lc --plot-only  # redraw from the runs kept there

Runs already finished in ``--runs`` (status ``ok``) are not run again.
"""

from __future__ import annotations

import argparse
import csv
import datetime
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "beacon.yaml"
HERE = Path(__file__).resolve().parent
SEEDS = range(1, 10)
STEPS = 40_000
WINDOW = 2_000
RANDOM_LINE = ("      random_moves: 0\n", "      random_moves: 0\n      calibration_steps: 1000000000\n")


def random_scenario(folder: Path) -> Path:
    """A copy of beacon.yaml whose learner never leaves its calibration: the bootstrap's random signal."""
    text = SCENARIO.read_text()
    if text.count(RANDOM_LINE[0]) != 1:
        raise SystemExit(f"{SCENARIO}: expected one line {RANDOM_LINE[0]!r} to add calibration_steps after")
    path = folder / "beacon_random.yaml"
    path.write_text(text.replace(*RANDOM_LINE))
    return path


def run(scenario: Path, seed: int, out: Path) -> Path:
    if not (out / "episodes.csv").exists() or '"status": "ok"' not in (out / "summary.json").read_text():
        subprocess.run(
            [
                sys.executable,
                "-m",
                "astrobaby",
                "run",
                str(scenario),
                "--seed",
                str(seed),
                "-o",
                str(out),
                "--no-progress",
            ],
            check=True,
            stdout=subprocess.DEVNULL,
            cwd=out.parent,
        )
    return out


def episodes(out: Path) -> list[dict]:
    with open(out / "episodes.csv", newline="") as f:
        return [
            {"start_step": int(r["start_step"]), "reached": int(r["reached"]), "dps": float(r["distance_per_step"])}
            for r in csv.DictReader(f)
        ]


def curve(rows: list[dict]) -> np.ndarray:
    """Mean distance_per_step of the episodes starting in each window of WINDOW steps."""
    out = np.full(STEPS // WINDOW, np.nan)
    for k in range(len(out)):
        inside = [r["dps"] for r in rows if k * WINDOW <= r["start_step"] < (k + 1) * WINDOW]
        if inside:
            out[k] = np.mean(inside)
    return out


def last_fifth(rows: list[dict]) -> tuple[float, float]:
    """Mean distance_per_step and fraction reached over the last 20 % of the episodes."""
    late = rows[-max(1, len(rows) // 5) :]
    return float(np.mean([r["dps"] for r in late])), float(np.mean([r["reached"] for r in late]))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=Path, help="keep the runs in this folder (default: a temporary one)")
    ap.add_argument("--plot-only", action="store_true", help="reuse the runs in --runs, run nothing new")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        folder = args.runs or Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        rand = random_scenario(folder)
        jobs = [
            (policy, seed, scenario) for seed in SEEDS for policy, scenario in (("learner", SCENARIO), ("random", rand))
        ]
        if args.plot_only:
            outs = [folder / f"{p}-{s}" for p, s, _ in jobs]
        else:
            # one after the other: runs in parallel are what `astrobaby sweep` (Dask) is for
            outs = [run(scenario, seed, folder / f"{policy}-{seed}") for policy, seed, scenario in jobs]
        data = {(p, s): episodes(o) for (p, s, _), o in zip(jobs, outs)}
    today = datetime.date.today().isoformat()
    curves = {p: np.array([curve(data[p, s]) for s in SEEDS]) for p in ("learner", "random")}
    write_csv(HERE / "learning_curves.csv", today, curves, data)
    plot(HERE / "learning_curves.png", today, curves)
    for s in SEEDS:
        (dl, rl), (dr, _) = last_fifth(data["learner", s]), last_fifth(data["random", s])
        print(f"seed {s}: last fifth {dl:.3f} vs random {dr:.3f} = {dl / dr:.1f}x, reached {rl:.0%}")
    return 0


def write_csv(path: Path, today: str, curves: dict, data: dict) -> None:
    with open(path, "w", newline="") as f:
        f.write(
            f"# measured {today}: scenarios/beacon.yaml, seeds 1-9, and a random policy "
            f"(calibration_steps: 1000000000) on the same seeds; docs/figures/learning_curves.py\n"
        )
        w = csv.writer(f)
        w.writerow(
            [
                "window_start_step",
                "learner_median",
                "learner_min",
                "learner_max",
                "random_median",
                "random_min",
                "random_max",
            ]
        )
        for k in range(STEPS // WINDOW):
            row = [k * WINDOW]
            for p in ("learner", "random"):
                v = curves[p][:, k]
                row += [f"{np.nanmedian(v):.4f}", f"{np.nanmin(v):.4f}", f"{np.nanmax(v):.4f}"]
            w.writerow(row)
        f.write("# per seed, last fifth of the episodes: mean distance_per_step, fraction reached\n")
        w.writerow(
            [
                "seed",
                "learner_distance_per_step",
                "random_distance_per_step",
                "ratio",
                "learner_reached",
                "random_reached",
            ]
        )
        for s in SEEDS:
            (dl, rl), (dr, rr) = last_fifth(data["learner", s]), last_fifth(data["random", s])
            w.writerow([s, f"{dl:.4f}", f"{dr:.4f}", f"{dl / dr:.2f}", f"{rl:.3f}", f"{rr:.3f}"])


def plot(path: Path, today: str, curves: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = (np.arange(STEPS // WINDOW) + 0.5) * WINDOW
    fig, ax = plt.subplots(figsize=(7, 3.6), dpi=110)
    for p, colour, label in (("learner", "C0", "learner"), ("random", "C7", "random policy (the bootstrap alone)")):
        c = curves[p]
        ax.fill_between(x, np.nanmin(c, axis=0), np.nanmax(c, axis=0), color=colour, alpha=0.25, lw=0)
        ax.plot(x, np.nanmedian(c, axis=0), color=colour, lw=2, label=f"{label}: median, range over seeds 1-9")
    ax.set_xlabel("step (0.2 s each)")
    ax.set_ylabel("start distance / steps (m per step)")
    ax.set_xlim(0, STEPS)
    ax.set_ylim(bottom=0)
    ax.set_title(f"scenarios/beacon.yaml (3-D), mean per {WINDOW}-step window; measured {today}", fontsize=9)
    ax.legend(loc="upper left", fontsize=8, frameon=False)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
