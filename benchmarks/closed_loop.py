"""The learner's cost in the closed loop: ``scenarios/beacon.yaml`` with the learner, and with a
constant schedule in its place, in one run.

Both sides are the same scenario -- the same robot, episodes (starts, reach, ``max_steps``) and
recording (``signals.csv`` every ``record_interval`` steps, ``episodes.csv``) -- run in-process by
:func:`astrobaby.cosim.run.run_scenario` without a progress bar; the schedule gives the mid-range
command (all zeros) every step and takes the learner's name, so that the recorded ``learner.action``
stays.  What the learner adds is the difference; the ratio of the wall times is what a user waits
(target ≤ 3)::

    python benchmarks/closed_loop.py               # [--steps 40000] [--repeat 1] [--profile]

Each round prints its own ratio (the two sides one after the other, under the same load), and with
``--repeat`` above 1 the median and range of those; the headline ratio is of the best of each side.
The CPU time of each side (this process's) is printed as well: what other jobs on the machine take
is not in it.  ``--profile`` also runs the learner's side under cProfile and prints the functions
with the most time of their own.  The learner's knowledge base is written into a temporary folder,
as a run writes it; the post-run writers (the figures, the same work whatever the controller) are
left out of both timings, so that the ratio is the closed loop's.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import statistics
import tempfile
import time
from pathlib import Path

import yaml

from astrobaby.cosim import run as run_module
from astrobaby.cosim.run import run_scenario
from astrobaby.cosim.scenario import load_scenario, scenario_from_text

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "beacon.yaml"


def constant_scenario() -> str:
    """beacon.yaml with its learner replaced by a schedule of zeros under the same name."""
    data = yaml.safe_load(SCENARIO.read_text(encoding="utf-8"))
    learner = data["components"]["learner"]["parameters"]
    m = learner["action_size"]
    data["components"]["learner"] = {
        "type": "schedule",
        "parameters": {"time": [0.0], "signals": {"action": [[0.0] * m]}},
    }
    data["connections"] = [c for c in data["connections"] if not c.strip().startswith("learner.")]
    data["record"] = [r for r in data["record"] if not r.startswith("learner.") or r == "learner.action"]
    ep = data["episodes"]
    ep["notify"] = [n for n in ep.get("notify", []) if n != "learner"]
    ep["log"] = {k: v for k, v in ep.get("log", {}).items() if "learner." not in str(v)}
    return yaml.safe_dump(data, sort_keys=False)


def timed(scenario, out: Path, steps: int) -> tuple[float, float]:
    """Wall and CPU seconds of one run (the CPU time of this process: what other jobs on the machine
    take from it is not in it)."""
    t0, c0 = time.perf_counter(), time.process_time()
    run_scenario(scenario, out, steps=steps, progress=False)
    return time.perf_counter() - t0, time.process_time() - c0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=40_000, help="steps of each run (default 40000)")
    ap.add_argument("--repeat", type=int, default=1, help="rounds, best of (default 1)")
    ap.add_argument("--profile", action="store_true", help="profile the learner's side as well")
    args = ap.parse_args(argv)
    run_module.write_results = lambda out, summary: {}  # no figures: the closed loop only
    learner, constant = load_scenario(SCENARIO), scenario_from_text(constant_scenario(), "beacon.yaml (constant)")
    best = {"learner": float("inf"), "constant": float("inf")}
    cpu = {"learner": float("inf"), "constant": float("inf")}
    ratios = []  # each round's own: the two sides one after the other, under the same load
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeat):
            took = {
                name: timed(scenario, Path(tmp) / f"{name}-{r}", args.steps)
                for name, scenario in (("constant", constant), ("learner", learner))
            }
            for name, (seconds, cpu_seconds) in took.items():
                best[name] = min(best[name], seconds)
                cpu[name] = min(cpu[name], cpu_seconds)
            ratios.append(took["learner"][0] / took["constant"][0])
            print(
                f"round {r + 1}: constant {took['constant'][0]:.2f} s, learner {took['learner'][0]:.2f} s "
                f"(ratio {ratios[-1]:.2f}); best so far {best['constant']:.2f} s and {best['learner']:.2f} s",
                flush=True,
            )
        if args.profile:
            prof = cProfile.Profile()
            prof.runcall(run_scenario, learner, Path(tmp) / "profiled", steps=args.steps, progress=False)
            pstats.Stats(prof).sort_stats("tottime").print_stats(25)
    one, other = best["learner"], best["constant"]
    print(f"beacon.yaml, {args.steps} steps: with the learner {one:.2f} s, with a constant schedule {other:.2f} s")
    print(f"ratio {one / other:.2f} (target <= 3); the learner adds {1e6 * (one - other) / args.steps:.0f} us per step")
    if len(ratios) > 1:
        print(f"each round's ratio: median {statistics.median(ratios):.2f}, {min(ratios):.2f}-{max(ratios):.2f}")
    print(
        f"CPU time, best of each side: {cpu['learner']:.2f} s and {cpu['constant']:.2f} s, ratio {cpu['learner'] / cpu['constant']:.2f}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
