"""``astrobaby sweep``: load and validate the sweep file, run it, say what happened."""

from __future__ import annotations

import argparse
from pathlib import Path

from .spec import load_sweep, parse_seeds

__all__ = ["cmd_sweep"]


def cmd_sweep(args: argparse.Namespace) -> int:
    from .execute import run_sweep

    seeds = parse_seeds(args.seeds) if args.seeds is not None else None
    sweep = load_sweep(args.sweep, seeds, args.steps)  # every case validated and built before anything runs
    out = args.output or Path("runs") / "sweeps" / sweep.name
    try:
        result = run_sweep(sweep, out, args.workers, args.scheduler, progress=not args.no_progress)
    finally:
        sweep.cleanup()
    n = len(result.rows)
    print(
        f"{n} runs ({result.ran} run, {result.skipped} finished before, {len(result.failed)} failed) "
        f"in {result.wall_time_s:.1f} s -> {out}/ (sweep.csv, summary.csv, figures/)"
    )
    return 1 if result.failed else 0
