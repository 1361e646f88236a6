"""The ``astrobaby`` command line (also ``python -m astrobaby``).

Commands come from :mod:`astrobaby.cosim.commands` and from the
``astrobaby.commands`` entry points (``kb``, ``export``, ``analyze``, ``report``:
an ``add_*(subparsers)`` function of a light ``commands`` module of each room),
and import their implementation only when they run.

Errors a user can cause (bad scenario, broken component, NaN from a slave)
print one line, ``astrobaby: error: <file:line: what>``, and exit with code 2;
``--debug`` shows the traceback instead.  Whatever was written before the
error (signals, episodes, summary) stays on disk.  ``run`` stopped by SIGINT
or SIGTERM between steps says so in one line and exits 130 or 143.
"""

from __future__ import annotations

import argparse
import os
import sys
from importlib.metadata import entry_points

from astrobaby import __version__

from .commands import add_commands
from .errors import AstrobabyError

__all__ = ["main"]


BUILT_IN = ("run", "simulate", "validate", "compare")


def _parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The command line for ``argv``; each command's module is imported only when that command runs.

    The other packages' commands (``astrobaby.commands`` entry points: kb, export, analyze, ...) are
    added when ``argv`` names one of them, or no command of the master (``--help``, a typo).
    """
    p = argparse.ArgumentParser(
        prog="astrobaby",
        description="Astro-baby: a robot that learns its own rules, "
        "and an FMI co-simulation master to couple it to any plant.",
    )
    p.add_argument("--version", action="version", version=f"astrobaby {__version__}")
    p.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    add_commands(sub)
    command = next((a for a in (sys.argv[1:] if argv is None else argv) if not a.startswith("-")), None)
    if command not in BUILT_IN:
        points = entry_points(group="astrobaby.commands")
        named = [ep for ep in points if ep.name == command]
        for ep in named or sorted(points, key=lambda e: e.name):
            ep.load()(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser(argv).parse_args(argv)
    try:
        return args.func(args)
    except AstrobabyError as exc:
        if args.debug:
            raise
        print(f"astrobaby: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("astrobaby: interrupted; results written so far are kept", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into a reader that stopped early (| head)
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # so that Python's own flush at exit is quiet too
        return 0


if __name__ == "__main__":
    sys.exit(main())
