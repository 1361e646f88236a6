"""The ``sweep`` command: its arguments only (Dask and the runs are imported when it runs)."""

from __future__ import annotations

import argparse
from pathlib import Path

from astrobaby.cosim.commands import lazy

__all__ = ["add_sweep"]


def add_sweep(sub) -> None:
    p = sub.add_parser(
        "sweep",
        help="run a scenario over seeds, settings and baselines on Dask (sweep.csv, summary.csv, figures)",
        description="Run the cases of a sweep file on every seed, each run a Dask task in a worker process; "
        "runs already finished in DIR are not run again.  Exit code 1 when a run failed, 2 for a bad sweep file.",
    )
    p.add_argument("sweep", type=Path, help="the sweep file (YAML: scenario or cases, seeds, grid, zip, baselines)")
    p.add_argument(
        "-o", "--output", type=Path, metavar="DIR", help="the sweep's folder (default: runs/sweeps/<sweep name>/)"
    )
    p.add_argument(
        "--workers", type=_positive, metavar="N", help="worker processes of the local cluster (default: one per core)"
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="submit to the Dask scheduler at ADDRESS (tcp://host:port) instead of a local cluster; "
        "its workers write into the output folder, which must be a path they share",
    )
    p.add_argument("--seeds", metavar="A:B", help="these seeds instead of the file's (A:B both included, or A,B,C)")
    p.add_argument(
        "--steps", type=_positive, metavar="N", help="steps of every run instead of the file's (a quick look)"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=lazy("astrobaby.sweep.cli", "cmd_sweep"))


def _positive(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if n <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {n}")
    return n
