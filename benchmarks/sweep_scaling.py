"""How ``astrobaby sweep`` scales with workers: the same 8 runs on 1 worker and on every core, in one run.

The 8 runs are ``scenarios/beacon_planar.yaml`` on seeds 1-8, ``--steps`` steps each (the learner
and the robot, as a sweep runs them).  Each side is a whole :func:`astrobaby.sweep.execute.run_sweep`
into a fresh folder -- starting the ``LocalCluster``, running, writing ``sweep.csv``, the summary and
the figures -- timed from the call to its return; the two sides alternate over ``--repeat`` rounds
and the best of each is kept.  Prints the wall times and the speedup, with the target (0.8 × the
cores) beside it::

    python benchmarks/sweep_scaling.py            # [--steps 12000] [--repeat 1] [--workers N]

The runs' episodes are checked to be the same on both sides (a sweep is reproducible whatever its
workers).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from astrobaby.sweep.execute import run_sweep
from astrobaby.sweep.spec import load_sweep

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "beacon_planar.yaml"


def timed(sweep_file: Path, out: Path, workers: int) -> float:
    sweep = load_sweep(sweep_file)
    t0 = time.perf_counter()
    result = run_sweep(sweep, out, workers=workers, progress=False)
    wall = time.perf_counter() - t0
    if result.failed or result.ran != 8:
        raise SystemExit(f"{out}: expected 8 runs, ran {result.ran} ({len(result.failed)} failed)")
    return wall


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=12_000, help="steps of each run (default 12000)")
    ap.add_argument("--repeat", type=int, default=1, help="rounds, best of (default 1)")
    ap.add_argument("--workers", type=int, default=os.cpu_count(), help="the many-worker side (default: cores)")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        sweep_file = Path(tmp) / "scaling.yaml"
        sweep_file.write_text(f"name: scaling\nscenario: {SCENARIO}\nseeds: {{from: 1, to: 8}}\nsteps: {args.steps}\n")
        best = {1: float("inf"), args.workers: float("inf")}
        for r in range(args.repeat):
            for n in best:
                out = Path(tmp) / f"w{n}-{r}"
                best[n] = min(best[n], timed(sweep_file, out, n))
                print(f"round {r + 1}: {n} worker(s): {best[n]:.1f} s", flush=True)
        one, many = best[1], best[args.workers]
        for s in range(1, 9):
            a = (Path(tmp) / "w1-0" / "runs" / "beacon_planar" / str(s) / "episodes.csv").read_bytes()
            b = (Path(tmp) / f"w{args.workers}-0" / "runs" / "beacon_planar" / str(s) / "episodes.csv").read_bytes()
            if a != b:
                raise SystemExit(f"seed {s}: the episodes differ between 1 and {args.workers} workers")
    speedup = one / many
    print(f"8 runs of {args.steps} steps: 1 worker {one:.1f} s, {args.workers} workers {many:.1f} s")
    print(f"speedup {speedup:.2f} (target >= {0.8 * args.workers:.1f} = 0.8 x {args.workers} cores)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
