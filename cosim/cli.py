"""The ``astrobaby`` command line (also ``python -m astrobaby``).

Commands come from :mod:`astrobaby.cosim.commands` and from the
``astrobaby.commands`` entry points (``kb``, ``export``, ``analyze``, ``report``:
an ``add_*(subparsers)`` function of a light ``commands`` module of each room),
and import their implementation only when they run.

Errors a user can cause (bad scenario, broken component, NaN from a slave)
print one line, ``astrobaby: error: <file:line: what>``, and exit with code 2;
``--debug`` shows the traceback instead.  Whatever was written before the
error (signals, episodes, summary) stays on disk.
"""

from __future__ import annotations

import argparse
import os
import sys
from importlib.metadata import entry_points, version

from .commands import add_commands
from .errors import AstrobabyError

__all__ = ["main"]


def _parser() -> argparse.ArgumentParser:
    """The whole command line; each command's module is imported only when that command runs."""
    p = argparse.ArgumentParser(
        prog="astrobaby",
        description="Astro-baby: a robot that learns its own rules, "
        "and an FMI co-simulation master to couple it to any plant.",
    )
    p.add_argument("--version", action="version", version=f"astrobaby {version('astrobaby')}")
    p.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    add_commands(sub)
    for ep in sorted(entry_points(group="astrobaby.commands"), key=lambda e: e.name):  # kb, export, analyze, ...
        ep.load()(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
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
