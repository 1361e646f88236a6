"""How long the command line takes to start, against a bare ``import fmpy``, measured side by side.

Each round runs every command once, in turn (so that a busy machine slows them alike); the figure
of a command is its best wall time over the rounds.  Target: each astrobaby command <= 2x the bare
``python -c "import fmpy"``.  The commands run as a user's Python does, caching bytecode
(``PYTHONDONTWRITEBYTECODE`` is removed from their environment: with it, an editable install's
sources are compiled anew at every start, while fmpy's, installed by pip, are not).

    python benchmarks/cli_startup.py [--rounds 30]
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def commands() -> dict[str, list[str]]:
    script = Path(sys.executable).with_name("astrobaby")
    astrobaby = [str(script)] if script.exists() else [shutil.which("astrobaby") or "astrobaby"]
    return {
        'python -c "import fmpy"': [sys.executable, "-c", "import fmpy"],
        "astrobaby --help": astrobaby + ["--help"],
        "astrobaby validate scenarios/beacon.yaml": astrobaby + ["validate", str(ROOT / "scenarios" / "beacon.yaml")],
        "astrobaby kb show --help": astrobaby + ["kb", "show", "--help"],
    }


def best_times(cmds: dict[str, list[str]], rounds: int) -> dict[str, float]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    best = dict.fromkeys(cmds, float("inf"))
    for _ in range(rounds):
        for name, argv in cmds.items():
            t0 = time.perf_counter()
            subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, cwd=ROOT, env=env)
            best[name] = min(best[name], time.perf_counter() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=30, help="rounds (default 30)")
    args = ap.parse_args()
    cmds = commands()
    best_times(cmds, 1)  # warm the file cache and the .pyc files
    best = best_times(cmds, args.rounds)
    base = best['python -c "import fmpy"']
    print(f"best of {args.rounds} rounds, wall time")
    print("| command | s | x import fmpy |\n| --- | --- | --- |")
    for name, t in best.items():
        print(f"| `{name}` | {t:.3f} | {t / base:.2f} |")


if __name__ == "__main__":
    main()
