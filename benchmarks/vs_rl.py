"""The schema learner against deep RL: Stable-Baselines3's PPO and SAC on the same tasks, seeds and starts.

Why: the paper's claim -- a robot that learns from scratch in a few thousand steps -- means something
only next to what a learning-control user would pick instead, measured on the same task, the same
episode starts and the same seeds.  What: on ``astrobaby/BeaconPlanar-v0`` (``planar``) and
``astrobaby/Beacon-v0`` (``3d``), for seeds 1-3,

- ``learner``: ``astrobaby run`` of the scenario (``beacon_planar.yaml``, 30 000 steps;
  ``beacon.yaml``, 40 000 steps) with ``--seed S``, its ``episodes.csv``;
- ``ppo``, ``sac``: SB3's ``PPO`` / ``SAC`` with SB3's default hyperparameters (``MlpPolicy``; PPO:
  ``n_steps`` 2048, batch 64, 10 epochs, lr 3e-4, gamma 0.99, GAE 0.95, clip 0.2; SAC: buffer 1e6,
  batch 256, lr 3e-4, tau 0.005, gamma 0.99, ``learning_starts`` 100, one gradient step per step,
  entropy coefficient ``auto``), one environment, ``seed=S``, on the CPU with one torch thread, up to
  ``--budget`` environment steps or ``--max-wall`` seconds of training, whichever comes first.

The environment's ``reset(seed=S)`` builds the co-simulation as ``astrobaby run --seed S`` does and
draws the episode starts with the same generator, so episode *k* starts at the same pose and beacon for
every method; the script checks this (the start distances of the episodes the learner's run and each RL
run have in common must be equal) and SB3's ``check_env`` on both environments before training.

Every episode is recorded as ``episodes.csv`` records it (the environment's own episodes manipulator):
the env step at its end, its steps, whether it reached the beacon, its start distance.  From these:
the reach rate and the mean distance per step (start distance / steps) over a window of the last 50
episodes, against environment steps; the env steps at which that reach rate first reaches 80 %; the
wall time of each run.  Written to ``benchmarks/results/vs_rl/`` (per run ``<method>_<task>_s<seed>.csv``
and ``.json``; ``curves.csv``, ``summary.csv``, ``checks.json``) and the figure ``docs/figures/vs_rl.png``::

    python benchmarks/vs_rl.py                        # --budget 200000 --max-wall 800 --jobs 2
    python benchmarks/vs_rl.py --quick                # 3000 steps, seed 1, into /tmp/vs_rl_quick
    python benchmarks/vs_rl.py --methods sac --budget 1000000 --max-wall 3600   # continue SAC
    python benchmarks/vs_rl.py --report               # tables and figure from what is there

Incremental: a (method, task, seed) run already at ``--budget`` is not run again; an RL run stopped
short (by ``--max-wall``, or killed after a checkpoint) continues from its last checkpoint (the model,
SAC's replay buffer and the generator of the episode starts, kept in ``runs/vs_rl/``; every
``--checkpoint`` steps and at the end): the episode in progress at the checkpoint is not recorded, the
next one starts where the uninterrupted run's next would.  Needs ``pip install -e '.[rl]'``.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
TASKS = {"planar": ("astrobaby/BeaconPlanar-v0", "beacon_planar.yaml"), "3d": ("astrobaby/Beacon-v0", "beacon.yaml")}
METHODS = ("learner", "ppo", "sac")
WINDOW, GOAL = 50, 0.8
COLUMNS = ("episode", "end_step", "steps", "reached", "start_distance")


# -- one run -------------------------------------------------------------------------------------


def unit_name(method: str, task: str, seed: int) -> str:
    return f"{method}_{task}_s{seed}"


def write_episodes(path: Path, rows: list[dict]) -> None:
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, COLUMNS)
        w.writeheader()
        w.writerows(rows)


def read_episodes(path: Path) -> list[dict]:
    if not path.is_file():
        return []
    with open(path, newline="", encoding="utf-8") as f:
        return [{k: float(v) if k == "start_distance" else int(v) for k, v in r.items()} for r in csv.DictReader(f)]


def run_learner(task: str, seed: int, budget: int, scratch: Path) -> tuple[list[dict], int]:
    """``astrobaby run`` of the task's scenario with ``--seed``: its episodes and steps."""
    import yaml

    scenario = ROOT / "scenarios" / TASKS[task][1]
    steps = min(budget, yaml.safe_load(scenario.read_text())["stop"]["steps"])
    out = scratch / unit_name("learner", task, seed)
    cmd = [sys.executable, "-m", "astrobaby", "run", str(scenario), "--seed", str(seed), "--steps", str(steps)]
    subprocess.run([*cmd, "-o", str(out), "--overwrite", "--no-progress"], check=True, stdout=subprocess.DEVNULL)
    with open(out / "episodes.csv", newline="", encoding="utf-8") as f:
        rows = [
            {
                "episode": int(r["episode"]),
                "end_step": int(r["start_step"]) + int(r["steps"]),
                "steps": int(r["steps"]),
                "reached": int(r["reached"]),
                "start_distance": float(r["start_distance"]),
            }
            for r in csv.DictReader(f)
        ]
    return rows, steps


def rl_env(task: str, run_seed: int, state: dict | None):
    """The task's env for SB3, seeded with ``seed`` at its first reset (whatever SB3 passes), its episode
    starts continued from ``state`` (a checkpoint) when given."""
    import gymnasium

    import astrobaby.gym  # noqa: F401  (registers the ids)

    class Seeded(gymnasium.Wrapper):
        first = True

        def reset(self, *, seed=None, options=None):
            if not self.first:
                return self.env.reset(options=options)
            self.first = False
            out = self.env.reset(seed=run_seed, options=options)
            if state is None:
                return out
            episodes = self.env.unwrapped.episodes
            episodes.rng.bit_generator.state = state["rng"]
            episodes._episode = state["episode"]
            return self.env.reset(options=options)

    return Seeded(gymnasium.make(TASKS[task][0]))


def run_rl(method: str, task: str, seed: int, budget: int, max_wall: float, every: int, scratch: Path, out: Path):
    """Train (or continue) SB3's ``method`` to ``budget`` env steps or ``max_wall`` s; checkpoints on the way."""
    import torch
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    torch.set_num_threads(1)
    algo = {"ppo": PPO, "sac": SAC}[method]
    name = unit_name(method, task, seed)
    ckpt = scratch / name
    ckpt.mkdir(parents=True, exist_ok=True)
    meta_path = ckpt / "state.json"
    state = json.loads(meta_path.read_text()) if meta_path.is_file() else None
    before = read_episodes(out / f"{name}.csv") if state else []
    offset, wall0 = (state["steps"], state["wall"]) if state else (0, 0.0)
    continued = [*state.get("continued", []), len(before)] if state else []  # episodes at which it went on
    env = rl_env(task, seed, state)
    venv = DummyVecEnv([lambda: Monitor(env)])
    if state:
        model = algo.load(ckpt / "model.zip", env=venv, device="cpu")
        if method == "sac":
            model.load_replay_buffer(ckpt / "replay.pkl")
    else:
        model = algo("MlpPolicy", venv, seed=seed, device="cpu", verbose=0)
    t0 = time.perf_counter()

    def rows() -> list[dict]:
        fin = env.unwrapped.episodes.finished
        new = [
            {
                "episode": len(before) + k,
                "end_step": offset + e.start_step + e.steps,
                "steps": e.steps,
                "reached": int(e.reached),
                "start_distance": round(e.start_value, 4),
            }
            for k, e in enumerate(fin)
        ]
        return before + new

    def save() -> None:
        model.save(ckpt / "model.zip")
        if method == "sac":
            model.save_replay_buffer(ckpt / "replay.pkl")
        episodes = env.unwrapped.episodes
        wall = wall0 + time.perf_counter() - t0
        write_episodes(out / f"{name}.csv", rows())
        rng = episodes.rng.bit_generator.state
        steps = int(model.num_timesteps)
        ckpt_state = {"steps": steps, "wall": wall, "rng": rng, "episode": episodes._episode, "continued": continued}
        meta_path.write_text(json.dumps(ckpt_state))
        write_meta(out, name, steps, wall, budget, stopped, continued)

    stopped = "budget"

    class Checkpoints(BaseCallback):
        def _on_step(self) -> bool:
            nonlocal stopped
            if (self.model.num_timesteps - offset) % every == 0:
                save()
            if time.perf_counter() - t0 > max_wall:
                stopped = "wall"
                return False
            return True

    remaining = budget - int(model.num_timesteps)
    if remaining > 0:
        model.learn(remaining, callback=Checkpoints(), reset_num_timesteps=state is None)
    save()
    venv.close()


def write_meta(out: Path, name: str, steps: int, wall: float, budget: int, stopped: str, continued: list[int]) -> None:
    import stable_baselines3
    import torch

    meta = {"steps": steps, "wall_s": round(wall, 1), "budget": budget, "stopped_by": stopped}
    meta["continued_at_episodes"] = continued  # each a checkpoint's continuation: one episode start skipped
    meta["versions"] = {"stable_baselines3": stable_baselines3.__version__, "torch": torch.__version__}
    (out / f"{name}.json").write_text(json.dumps(meta, indent=1) + "\n")


def run_unit(args) -> None:
    method, task, seed = args.unit.split(":")
    seed = int(seed)
    args.out.mkdir(parents=True, exist_ok=True)
    if method == "learner":
        t0 = time.perf_counter()
        rows, steps = run_learner(task, seed, args.budget, args.scratch)
        write_episodes(args.out / f"{unit_name(method, task, seed)}.csv", rows)
        meta = {"steps": steps, "wall_s": round(time.perf_counter() - t0, 1), "stopped_by": "scenario's stop"}
        (args.out / f"{unit_name(method, task, seed)}.json").write_text(json.dumps(meta, indent=1) + "\n")
    else:
        run_rl(method, task, seed, args.budget, args.max_wall, args.checkpoint, args.scratch, args.out)


# -- checks ----------------------------------------------------------------------------------------


def check_envs(tasks: list[str]) -> dict:
    """SB3's ``check_env`` on each task's environment: ``passed`` and the warnings it gave."""
    import warnings

    import gymnasium
    from stable_baselines3.common.env_checker import check_env

    import astrobaby.gym  # noqa: F401

    result = {}
    for task in tasks:
        env = gymnasium.make(TASKS[task][0]).unwrapped
        with warnings.catch_warnings(record=True) as said:
            warnings.simplefilter("always")
            try:
                check_env(env)
                passed = True
            except Exception as exc:  # reported, not raised: the comparison still runs
                passed = f"{type(exc).__name__}: {exc}"
        env.close()
        result[TASKS[task][0]] = {"passed": passed, "warnings": sorted({str(w.message) for w in said})}
    return result


def same_starts(out: Path, tasks: list[str], seeds: list[int]) -> dict:
    """For each task and seed: do the episodes every method has start at the same distance?  (Up to a
    run's first continuation from a checkpoint, after which its starts are one episode on.)"""
    result = {}
    for task in tasks:
        for seed in seeds:
            runs = {m: read_episodes(out / f"{unit_name(m, task, seed)}.csv") for m in METHODS}
            runs = {m: r for m, r in runs.items() if r}
            if len(runs) < 2:
                continue
            n = min(len(r) for r in runs.values())
            for m in runs:
                meta = json.loads((out / f"{unit_name(m, task, seed)}.json").read_text())
                n = min([n, *meta.get("continued_at_episodes", [])])
            ref = [r["start_distance"] for r in next(iter(runs.values()))[:n]]
            ok = all(np.allclose([r["start_distance"] for r in rs[:n]], ref, atol=1e-3) for rs in runs.values())
            result[f"{task} seed {seed}"] = {"episodes_compared": n, "methods": sorted(runs), "same": bool(ok)}
    return result


# -- curves, tables, figure ------------------------------------------------------------------------


def windowed(rows: list[dict]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Env steps at each episode's end from the 50th on; reach rate and mean distance per step over the
    last 50 episodes there."""
    if len(rows) < WINDOW:
        return np.array([]), np.array([]), np.array([])
    end = np.array([r["end_step"] for r in rows], dtype=float)
    reached = np.array([r["reached"] for r in rows], dtype=float)
    steps = np.array([r["steps"] for r in rows], dtype=float)
    dps = np.where(steps > 0, np.array([r["start_distance"] for r in rows]) / np.maximum(steps, 1), np.nan)
    kernel = np.ones(WINDOW) / WINDOW
    rate = np.convolve(reached, kernel, "valid")
    dps_w = np.array([np.nanmean(dps[k : k + WINDOW]) for k in range(len(rows) - WINDOW + 1)])
    return end[WINDOW - 1 :], rate, dps_w


def grid_curve(rows: list[dict], grid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The windowed reach rate and distance per step at each grid step (NaN before the 50th episode)."""
    end, rate, dps = windowed(rows)
    idx = np.searchsorted(end, grid, side="right") - 1
    ok = idx >= 0
    out_rate, out_dps = np.full(grid.shape, np.nan), np.full(grid.shape, np.nan)
    out_rate[ok], out_dps[ok] = rate[idx[ok]], dps[idx[ok]]
    return out_rate, out_dps


def steps_to_goal(rows: list[dict]) -> int | None:
    end, rate, _ = windowed(rows)
    hit = np.nonzero(rate >= GOAL - 1e-12)[0]
    return int(end[hit[0]]) if hit.size else None


def report(out: Path, figure: Path, tasks: list[str], seeds: list[int]) -> None:
    """``curves.csv``, ``summary.csv`` and the figure from the runs' episodes in ``out``."""
    runs = {}
    for task in tasks:
        for method in METHODS:
            for seed in seeds:
                name = unit_name(method, task, seed)
                if (out / f"{name}.json").is_file():
                    meta = json.loads((out / f"{name}.json").read_text())
                    runs[method, task, seed] = (read_episodes(out / f"{name}.csv"), meta)
    if not runs:
        raise SystemExit(f"{out}: no runs to report")
    top = max(meta["steps"] for _, meta in runs.values())
    grid = np.unique(np.round(np.geomspace(1000, top, 80)).astype(int))
    with open(out / "curves.csv", "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["method", "task", "seed", "env_steps", "reach_rate", "distance_per_step"])
        for (method, task, seed), (rows, meta) in runs.items():
            rate, dps = grid_curve(rows, grid[grid <= meta["steps"]])
            for g, r, d in zip(grid, rate, dps):
                if np.isfinite(r):
                    w.writerow([method, task, seed, g, f"{r:.3f}", f"{d:.4f}"])
    summary = summarize(runs, tasks, seeds)
    with open(out / "summary.csv", "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, list(summary[0]))
        w.writeheader()
        w.writerows(summary)
    for row in summary:
        print(", ".join(f"{k} {v}" for k, v in row.items()))
    plot(runs, grid, tasks, seeds, figure)


def summarize(runs: dict, tasks: list[str], seeds: list[int]) -> list[dict]:
    """Per method and task: steps to 80 % (per seed and median), final window, steps reached, wall time."""
    table = []
    for task in tasks:
        for method in METHODS:
            mine = [(s, *runs[method, task, s]) for s in seeds if (method, task, s) in runs]
            if not mine:
                continue
            hits = [steps_to_goal(rows) for _, rows, _ in mine]
            final = [windowed(rows) for _, rows, _ in mine]
            reached = [m["steps"] for _, _, m in mine]
            median = np.median([np.inf if h is None else h for h in hits])
            table.append(
                {
                    "method": method,
                    "task": task,
                    "seeds": " ".join(str(s) for s, _, _ in mine),
                    "steps_to_80": " ".join("-" if h is None else str(h) for h in hits),
                    "median_steps_to_80": "not reached" if np.isinf(median) else int(median),
                    "env_steps": " ".join(str(r) for r in reached),
                    "final_reach": " ".join(f"{f[1][-1]:.2f}" if f[1].size else "-" for f in final),
                    "final_distance_per_step": " ".join(f"{f[2][-1]:.3f}" if f[2].size else "-" for f in final),
                    "wall_s": " ".join(str(m["wall_s"]) for _, _, m in mine),
                }
            )
    return table


def plot(runs: dict, grid: np.ndarray, tasks: list[str], seeds: list[int], figure: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colors = {"learner": "tab:blue", "ppo": "tab:orange", "sac": "tab:green"}
    labels = {"learner": "schema learner", "ppo": "PPO (SB3 defaults)", "sac": "SAC (SB3 defaults)"}
    titles = {"planar": "BeaconPlanar-v0 (plane)", "3d": "Beacon-v0 (3-D)"}
    fig, axes = plt.subplots(1, len(tasks), figsize=(6.2 * len(tasks), 4.6), squeeze=False, sharey=True)
    for ax, task in zip(axes[0], tasks):
        for method in METHODS:
            curves = [grid_curve(runs[method, task, s][0], grid)[0] for s in seeds if (method, task, s) in runs]
            if not curves:
                continue
            c = np.array(curves)
            tops = [runs[method, task, s][1]["steps"] for s in seeds if (method, task, s) in runs]
            c[:, grid > min(tops)] = np.nan  # only where every seed has run
            ok = np.all(np.isfinite(c), axis=0)
            if not ok.any():
                continue
            g, c = grid[ok], c[:, ok]
            ax.fill_between(g, c.min(0), c.max(0), color=colors[method], alpha=0.2, lw=0)
            ax.plot(g, np.median(c, 0), color=colors[method], lw=2, label=f"{labels[method]}, {len(curves)} seeds")
        ax.axhline(GOAL, color="0.4", ls=":", lw=1)
        ax.set_xscale("log")
        ax.set_xlim(5000, grid[-1])
        ax.set_ylim(-0.02, 1.02)
        ax.set_title(titles[task])
        ax.set_xlabel("environment steps (0.2 s each)")
        ax.grid(True, which="major", alpha=0.3)
    axes[0][0].set_ylabel(f"beacon reached, last {WINDOW} episodes")
    axes[0][0].legend(loc="center left", fontsize=9)
    fig.suptitle("Reach rate against environment steps: median and range over seeds 1-3", fontsize=11)
    fig.tight_layout()
    figure.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(figure, dpi=110)
    plt.close(fig)


# -- the whole comparison ----------------------------------------------------------------------------


def done(out: Path, method: str, task: str, seed: int, budget: int) -> bool:
    path = out / f"{unit_name(method, task, seed)}.json"
    if not path.is_file():
        return False
    meta = json.loads(path.read_text())
    return method == "learner" or meta["steps"] >= budget


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--budget", type=int, default=200_000, help="env steps of each PPO/SAC run (default 200000)")
    ap.add_argument("--max-wall", type=float, default=800, help="s of training per PPO/SAC run and call (800)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--methods", nargs="+", choices=METHODS, default=list(METHODS))
    ap.add_argument("--tasks", nargs="+", choices=list(TASKS), default=list(TASKS))
    ap.add_argument("--jobs", type=int, default=2, help="runs at once, each its own process (default 2)")
    ap.add_argument("--checkpoint", type=int, default=20_000, help="env steps between checkpoints (20000)")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "vs_rl")
    ap.add_argument("--scratch", type=Path, default=ROOT / "runs" / "vs_rl", help="checkpoints, learner runs")
    ap.add_argument("--figure", type=Path, default=ROOT / "docs" / "figures" / "vs_rl.png")
    ap.add_argument("--quick", action="store_true", help="3000 steps, seed 1, into /tmp/vs_rl_quick")
    ap.add_argument("--report", action="store_true", help="only the tables and figure from what is there")
    ap.add_argument("--unit", help=argparse.SUPPRESS)  # METHOD:TASK:SEED, run in this process
    args = ap.parse_args(argv)
    if args.quick:
        quick = Path("/tmp/vs_rl_quick")
        args.budget, args.seeds, args.checkpoint = 3000, [1], 1000
        args.out, args.scratch, args.figure = quick / "results", quick / "scratch", quick / "vs_rl.png"
    if args.unit:
        run_unit(args)
        return 0
    args.out.mkdir(parents=True, exist_ok=True)
    if not args.report:
        rl_tasks = args.tasks if {"ppo", "sac"} & set(args.methods) else []
        checks = {"sb3_check_env": check_envs(rl_tasks)} if rl_tasks else {}
        print(json.dumps(checks, indent=1), flush=True)
        units = [
            (m, t, s)
            for m in args.methods
            for t in args.tasks
            for s in args.seeds
            if not done(args.out, m, t, s, args.budget)
        ]
        with ThreadPoolExecutor(args.jobs) as pool:
            failed = [unit_name(*u) for u, code in zip(units, pool.map(lambda u: launch(args, *u), units)) if code]
        if failed:
            print(f"failed: {' '.join(failed)} (their last checkpoint is kept; run again to continue)", flush=True)
        checks["same_starts"] = same_starts(args.out, args.tasks, args.seeds)
        old = json.loads((args.out / "checks.json").read_text()) if (args.out / "checks.json").is_file() else {}
        (args.out / "checks.json").write_text(json.dumps({**old, **checks}, indent=1) + "\n")
    report(args.out, args.figure, args.tasks, args.seeds)
    return 0


def launch(args, method: str, task: str, seed: int) -> int:
    """One run in its own (niced) process; its exit code."""
    cmd = [sys.executable, __file__, "--unit", f"{method}:{task}:{seed}", "--budget", str(args.budget)]
    cmd += ["--max-wall", str(args.max_wall), "--checkpoint", str(args.checkpoint)]
    cmd += ["--out", str(args.out), "--scratch", str(args.scratch)]
    t0 = time.perf_counter()
    code = subprocess.run(cmd, preexec_fn=lambda: os.nice(5)).returncode
    print(f"{unit_name(method, task, seed)}: exit {code}, {time.perf_counter() - t0:.0f} s", flush=True)
    return code


if __name__ == "__main__":
    raise SystemExit(main())
