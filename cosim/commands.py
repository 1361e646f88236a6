"""The master's commands: ``run``, ``simulate``, ``validate``, ``compare``, ``export``.

This module only declares arguments; it imports nothing heavy.  A command's
implementation is imported when that command runs (:func:`lazy`), so that
``astrobaby --help`` and ``astrobaby validate`` start at once.  Other rooms
declare their commands the same way (``astrobaby.commands`` entry points naming
an ``add_*`` function of their own ``commands`` module).
"""

from __future__ import annotations

import argparse
import json
import shutil
import signal
import sys
from collections.abc import Callable
from importlib import import_module
from importlib.metadata import entry_points
from pathlib import Path

from .errors import ScenarioError

__all__ = ["lazy", "add_commands", "add_export", "component_arguments", "outcome"]


def lazy(module: str, function: str) -> Callable[[argparse.Namespace], int]:
    """A command function that imports ``module`` only when it is called, then calls ``module.function``."""

    def command(args: argparse.Namespace) -> int:
        return getattr(import_module(module), function)(args)

    command.__qualname__ = command.__name__ = f"{module}.{function}"
    return command


def add_commands(sub) -> None:
    """The master's own commands on the ``astrobaby`` subparsers ``sub``."""
    run = sub.add_parser("run", help="run a scenario and write its results")
    run.add_argument("scenario", type=Path, help="scenario YAML file, or an SSP (.ssp) system")
    run.add_argument("-o", "--output", type=Path, help="results folder (default: runs/<scenario name>/)")
    run.add_argument("--seed", type=int, help="override the scenario's seed")
    run.add_argument("--steps", type=int, help="override the number of steps")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    run.add_argument(
        "--resume",
        type=Path,
        metavar="DIR",
        help="continue from what the components of the run in DIR wrote (the learner's knowledge)",
    )
    run.add_argument(
        "--overwrite",
        action="store_true",
        help="replace the earlier run's files in the results folder (otherwise a folder that holds a run is refused)",
    )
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

    val = sub.add_parser("validate", help="check a scenario, an SSP or a sweep file without running it")
    val.add_argument("scenario", type=Path, help="scenario YAML file, SSP (.ssp) system, or sweep file")
    val.set_defaults(func=cmd_validate)

    cmp = sub.add_parser(
        "compare",
        help="compare a result CSV with a reference CSV (FMI Cross-Check rule)",
        description="Compare a result CSV with a reference CSV by the FMI Cross-Check rule.",
    )
    cmp.add_argument("result", type=Path, help="result CSV, 'time' first")
    cmp.add_argument("reference", type=Path, help="reference CSV, 'time' first")
    cmp.add_argument("--names", nargs="+", metavar="NAME", help="signals to compare (default: all of the reference)")
    cmp.set_defaults(func=lazy("astrobaby.cosim.compare", "cmd_compare"))


def add_export(sub) -> None:
    """The ``export`` command; its kinds (``plant``, ``controller``) from the ``astrobaby.exports`` entry points."""
    export = sub.add_parser("export", help="export a component as an FMI 2.0 co-simulation FMU")
    kinds = export.add_subparsers(dest="export_kind", required=True, metavar="KIND")
    for ep in sorted(entry_points(group="astrobaby.exports"), key=lambda e: e.name):
        ep.load()(kinds)


def component_arguments(parser, component_type: str, default_out: Path) -> None:
    """The options every export kind has: ``--component``, ``--param NAME=VALUE``, ``-o``."""
    parser.add_argument("--component", help=f"which {component_type} component (when the scenario has several)")
    parser.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a parameter of the component, over the scenario's (value in YAML: mass=12, inertia=[1,2,2])",
    )
    parser.add_argument("-o", "--output", type=Path, default=default_out, help=f"the FMU (default {default_out})")


def cmd_validate(args: argparse.Namespace) -> int:
    from .loops import describe_loop
    from .scenario import scenario_from_data
    from .yamlsrc import load

    if args.scenario.suffix.lower() == ".ssp":
        from .ssp import load_ssp

        scenario = load_ssp(args.scenario, None, None)
    else:
        data, lines = load(args.scenario)  # read once: a sweep file, or the scenario (as load_scenario reads it)
        if isinstance(data, dict) and "components" not in data and ("scenario" in data or "cases" in data):
            return _validate_sweep(args.scenario)  # a sweep file names its scenario instead of holding components
        scenario = scenario_from_data(data, lines, args.scenario)
    try:
        built = scenario.build()
    finally:
        scenario.cleanup()
    print(
        f"{args.scenario}: ok ({len(built.system.slaves)} components, "
        f"{len(built.system.connections)} connections, {built.steps} steps)"
    )
    iterate = built.algorithm.options.iterate_loops
    for loop in built.algorithm.loops:
        what = "iterated to a fixed point" if iterate else "not iterated: set algebraic_loops.iterate"
        print(f"{args.scenario}: algebraic loop {describe_loop(built.system, loop)} ({what})")
    return 0


def _validate_sweep(path: Path) -> int:
    """``validate`` of a sweep file: every case built, as ``astrobaby sweep`` would before its first run."""
    from astrobaby.sweep.spec import load_sweep

    def count(n: int, what: str) -> str:
        return f"{n} {what}{'s' * (n != 1)}"

    sweep = load_sweep(path)
    try:
        made = (
            f"{count(len(sweep.cases), 'case')} on {count(len(sweep.seeds), 'seed')}, {count(len(sweep.jobs()), 'run')}"
        )
        print(f"{path}: ok (a sweep: {made})")
    finally:
        sweep.cleanup()
    return 0


def cmd_simulate(args: argparse.Namespace) -> int:
    from .simulate import parse_start, simulate_fmu

    outputs = [n.strip() for n in args.output.split(",") if n.strip()] if args.output else None
    result = simulate_fmu(
        args.fmu,
        args.out,
        args.input,
        args.start_time,
        args.stop_time,
        args.step_size,
        args.output_interval,
        outputs,
        parse_start(args.start),
        not args.no_progress,
    )
    ended = f" (the FMU asked to terminate at t={result['stop_time']:g} s)" if result["terminated"] else ""
    print(f"{result['steps']} steps of {result['step_size']:g} s to t={result['stop_time']:g} s{ended} -> {args.out}")
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    from .run import run_scenario
    from .scenario import load_scenario

    if args.scenario.suffix.lower() == ".ssp":
        from .ssp import load_ssp

        scenario = load_ssp(args.scenario, args.stop_time, args.step_size)
    else:
        if args.stop_time is not None or args.step_size is not None:
            raise ScenarioError(
                f"{args.scenario}: --stop-time and --step-size are for .ssp files; a scenario sets step and stop itself"
            )
        scenario = load_scenario(args.scenario)
    out = args.output or Path("runs") / scenario.spec.name
    earlier = [n for n in earlier_run(out) if (Path(out) / n).resolve() != args.scenario.resolve()]
    continues = args.resume is not None and Path(args.resume).resolve() == Path(out).resolve()
    if earlier and not continues:
        if not args.overwrite and not never_stepped(out):
            scenario.cleanup()
            raise ScenarioError(
                f"{out}: holds an earlier run ({', '.join(earlier)}); give --overwrite to replace it, another -o, "
                f"or --resume {out} to continue from it"
            )
        remove_run(out, earlier)
    try:
        result = run_scenario(
            scenario, out, seed=args.seed, steps=args.steps, progress=not args.no_progress, resume=args.resume
        )
    finally:
        scenario.cleanup()
    if args.resume is not None and result.get("first_step") is None:
        print(
            f"astrobaby: note: --resume {args.resume}: its files keep no run state (kept before runs were): "
            "the knowledge continues, the episodes, steps and random streams start again",
            file=sys.stderr,
        )
    stopped = result.get("interrupted")
    if stopped:  # a signal stopped it between steps: one line, exit 128 + the signal's number (130, 143)
        print(
            f"astrobaby: interrupted by {stopped['signal']} at step {stopped['step']} (t={stopped['time']:g} s); "
            f"results written so far are kept -> {out}/",
            file=sys.stderr,
        )
        return 128 + signal.Signals[stopped["signal"]].value
    first = result.get("first_step") or 0
    since = f" from step {first}" if first else ""
    print(f"{result['steps'] - first} steps{since} in {result['wall_time_s']:.2f} s{outcome(result)} -> {out}/")
    return 0


#: what a run writes into its folder (besides the files its summary lists): what --overwrite removes
RUN_FILES = ("summary.json", "episodes.csv", "signals.csv", "analysis.json", "report.html", "figures")


def earlier_run(out: Path) -> list[str]:
    """The files of an earlier run in ``out`` (empty when there is none: no ``summary.json``)."""
    out = Path(out)
    summary = out / "summary.json"
    if not summary.is_file():
        return []
    try:
        listed = json.loads(summary.read_text(encoding="utf-8")).get("files") or []
    except (json.JSONDecodeError, UnicodeDecodeError, AttributeError):
        listed = []
    names = {n for n in listed if isinstance(n, str) and Path(n).name == n} | set(RUN_FILES)
    for name in list(names):  # a SQLite file's journal and WAL files go with it
        names |= {name + "-wal", name + "-shm", name + "-journal"}
    return sorted(n for n in names if (out / n).exists())


def never_stepped(out: Path) -> bool:
    """The earlier run in ``out`` ended in an error before its first step (a refused resume, a component
    that failed to start): its files hold nothing it made, and a run may take the folder without
    ``--overwrite``."""
    try:
        summary = json.loads((Path(out) / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    return (
        isinstance(summary, dict)
        and summary.get("status") == "error"
        and summary.get("steps") == (summary.get("first_step") or 0)
    )


def remove_run(out: Path, names: list[str]) -> None:
    """Remove the earlier run's files ``names`` (from :func:`earlier_run`) from ``out``; nothing else."""
    for name in names:
        path = Path(out) / name
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
        else:
            path.unlink()


def outcome(summary: dict) -> str:
    """What a finished run achieved, for its last line: `` (120 episodes, 98 % reached in the last fifth, 5321 schemata)``.

    Empty for a run without episodes that ran to its end.  ``schemata``: the sum of what the components report under that
    key in their summaries (the learner does).  A run a component ended says so: `` (terminated: plant asked
    to end the simulation at t=1 s)``.  Commands a component clipped to its actuators' ranges (what the
    components report under ``commands_clipped``, per channel) are a warning, last, with the channels that
    clipped: `` (…, 1234 commands clipped: robot.main 1200, robot.yaw 34)``.
    """
    parts = []
    if summary.get("episodes"):
        parts.append(f"{summary['episodes']} episodes")
        reached = summary.get("reached_last_fifth")
        if reached is not None:
            parts.append(f"{100 * reached:.0f} % reached in the last fifth")
        counts = [c["schemata"] for c in (summary.get("components") or {}).values() if "schemata" in c]
        if counts:
            parts.append(f"{sum(counts):.0f} schemata")
    ended = summary.get("terminated")
    if ended:
        parts.append(f"terminated: {ended['component']} asked to end the simulation at t={ended['time']:g} s")
    clipped = {
        f"{name}.{channel}": count
        for name, c in (summary.get("components") or {}).items()
        if isinstance(c.get("commands_clipped"), dict)
        for channel, count in c["commands_clipped"].items()
        if count
    }
    if clipped:
        where = ", ".join(f"{channel} {count}" for channel, count in clipped.items())
        parts.append(f"{sum(clipped.values())} commands clipped: {where}")
    if not parts:
        return ""
    return f" ({', '.join(parts)})"
