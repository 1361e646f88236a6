"""The ``astrobaby`` command line.

Errors a user can cause (bad scenario, broken component, NaN from a slave)
print one line, ``astrobaby: error: <file:line: what>``, and exit with code 2;
``--debug`` shows the traceback instead.  Whatever was written before the
error (signals, episodes, summary) stays on disk.
"""

from __future__ import annotations

import argparse
import os
import sys
from importlib.metadata import entry_points
from pathlib import Path

from .errors import AstrobabyError, ScenarioError

__all__ = ["main"]


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="astrobaby", description="Astro-baby: a robot that learns its own rules, "
                                "and an FMI co-simulation master to couple it to any plant.")
    p.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    run = sub.add_parser("run", help="run a scenario and write its results")
    run.add_argument("scenario", type=Path, help="scenario YAML file, or an SSP (.ssp) system")
    run.add_argument("-o", "--output", type=Path, help="results folder (default: runs/<scenario name>/)")
    run.add_argument("--seed", type=int, help="override the scenario's seed")
    run.add_argument("--steps", type=int, help="override the number of steps")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    run.add_argument("--resume", type=Path, metavar="DIR",
                     help="continue learning from DIR/kb.sqlite (default: start with no knowledge)")
    run.add_argument("--stop-time", type=float, help="SSP only: stop time (default: DefaultExperiment)")
    run.add_argument("--step-size", type=float, help="SSP only: communication step (default: stop time / 500)")
    run.set_defaults(func=cmd_run)

    sim = sub.add_parser("simulate", help="run one FMU through the master (fmi-cross-check CSV out)")
    sim.add_argument("fmu", type=Path, help="the FMU (FMI 2.0 or 3.0)")
    sim.add_argument("--input", type=Path, help="input CSV (first column time, then FMU input names)")
    sim.add_argument("--start-time", type=float)
    sim.add_argument("--stop-time", type=float)
    sim.add_argument("--step-size", type=float, help="communication step (default: DefaultExperiment)")
    sim.add_argument("--output-interval", type=float, help="interval between result rows (s)")
    sim.add_argument("--output", help="comma-separated variables to record (default: every output)")
    sim.add_argument("--start", nargs="*", default=[], metavar="NAME=VALUE", help="start values")
    sim.add_argument("-o", "--out", type=Path, required=True, help="result CSV")
    sim.add_argument("--no-progress", action="store_true")
    sim.set_defaults(func=cmd_simulate)

    from .compare import add_parser as add_compare

    add_compare(sub)
    for ep in entry_points(group="astrobaby.commands"):   # commands of other packages (kb show)
        ep.load()(sub)

    val = sub.add_parser("validate", help="check a scenario without running it")
    val.add_argument("scenario", type=Path)
    val.set_defaults(func=cmd_validate)
    return p


def cmd_validate(args: argparse.Namespace) -> int:
    from .scenario import load_scenario

    from .loops import describe_loop

    scenario = load_scenario(args.scenario)
    built = scenario.build()
    print(f"{args.scenario}: ok ({len(built.system.slaves)} components, "
          f"{len(built.system.connections)} connections, {built.steps} steps)")
    iterate = built.algorithm.options.iterate_loops
    for loop in built.algorithm.loops:
        what = "iterated to a fixed point" if iterate else "not iterated: set algebraic_loops.iterate"
        print(f"{args.scenario}: algebraic loop {describe_loop(built.system, loop)} ({what})")
    return 0


def cmd_simulate(args: argparse.Namespace) -> int:
    from .simulate import parse_start, simulate_fmu

    outputs = [n.strip() for n in args.output.split(",") if n.strip()] if args.output else None
    result = simulate_fmu(args.fmu, args.out, args.input, args.start_time, args.stop_time, args.step_size,
                          args.output_interval, outputs, parse_start(args.start), not args.no_progress)
    print(f"{result['steps']} steps of {result['step_size']:g} s to t={result['stop_time']:g} s -> {args.out}")
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    from .run import run_scenario
    from .scenario import load_scenario

    if args.scenario.suffix.lower() == ".ssp":
        from .ssp import load_ssp

        scenario = load_ssp(args.scenario, args.stop_time, args.step_size)
    else:
        if args.stop_time is not None or args.step_size is not None:
            raise ScenarioError(f"{args.scenario}: --stop-time and --step-size are for .ssp files; "
                                "a scenario sets step and stop itself")
        scenario = load_scenario(args.scenario)
    out = args.output or Path("runs") / scenario.spec.name
    try:
        result = run_scenario(scenario, out, seed=args.seed, steps=args.steps, progress=not args.no_progress,
                              resume=args.resume)
    finally:
        scenario.cleanup()
    print(f"{result['steps']} steps in {result['wall_time_s']:.2f} s -> {out}/")
    return 0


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
    except BrokenPipeError:            # output piped into a reader that stopped early (| head)
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())     # so that Python's own flush at exit is quiet too
        return 0


if __name__ == "__main__":
    sys.exit(main())
