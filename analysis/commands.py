"""The analysis commands, ``analyze`` and ``report``: their arguments only.

Their modules (:mod:`astrobaby.analysis.analyze`, :mod:`astrobaby.analysis.report`,
with python-control, SciPy and Matplotlib behind them) are imported when the
command runs.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from astrobaby.cosim.commands import lazy

__all__ = ["add_analyze", "add_report"]


def add_analyze(sub) -> None:
    p = sub.add_parser("analyze", help="control-theoretic analysis of a run (analysis.json, figures)")
    p.add_argument("dir", type=Path, help="a results folder of astrobaby run")
    p.add_argument("--episodes", type=int, default=20, help="episodes per baseline run (default 20)")
    p.add_argument("--no-baselines", action="store_true", help="do not run the baselines")
    p.add_argument("--late", type=float, default=1 / 3, help="fraction of episodes counted as late (default 1/3)")
    p.add_argument("--window", type=int, default=1000, help="steps per window of stage detection (default 1000)")
    p.add_argument(
        "--chatter-threshold",
        type=float,
        default=0.05,
        help="chatter amplitude (rad) below which the motion counts as oscillation-free (default 0.05)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.set_defaults(func=lazy("astrobaby.analysis.analyze", "cmd_analyze"))


def add_report(sub) -> None:
    r = sub.add_parser("report", help="one self-contained HTML page about a run or a sweep (DIR/report.html)")
    r.add_argument("run", type=Path, metavar="DIR", help="a results folder of `astrobaby run` or `astrobaby sweep`")
    r.add_argument("-o", "--output", type=Path, help="the HTML file (default: DIR/report.html)")
    r.add_argument("--top", type=_count, default=5, help="schemata shown per level")
    r.set_defaults(func=lazy("astrobaby.analysis.report", "cmd_report"))


def _count(text: str) -> int:
    n = int(text)
    if n < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {n}")
    return n
