"""What ``isolate: true`` costs per step: the same FMU through the master, in-process and in a child process.

Two FMUs, each built into a temporary directory at startup:

* the project's ``ode`` test FMU (FMI 2.0, ``x' = -a*x + b*u``, exact solution per step: the FMU
  costs almost nothing, so what is measured is the crossing), its input ``u`` fed by a schedule;
* the C plant FMU (``fmus/thruster``, FMI 2.0, 4 substeps), its ``thrust`` vector fed by a schedule,
  all its outputs read every step (12 values: what a learner against it reads).

Each is run by our master from a scenario text (``Execution`` + ``FixedStepAlgorithm``, no recorder,
no progress bar), once with ``isolate: false`` and once with ``isolate: true``: per step the inputs
are set, the FMU steps and its outputs are read.  Every side is set up outside the timing and takes
one untimed step; then ``--steps`` steps are timed.  Best of ``--repeat`` runs, the sides interleaved
so that machine noise hits all of them.  The outputs at the end must be equal, isolated or not.  Last,
a bare pipe round trip between two processes that block in ``read``: what waking a process costs on
the machine of the day, which the spin of :mod:`~astrobaby.cosim.fmu.protocol` avoids.

Run as ``python benchmarks/fmu_isolation.py [--steps N] [--repeat R]``.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import tempfile
import time
from pathlib import Path

import astrobaby.cosim.fmu  # noqa: F401  (registers the ``fmu`` component type)
from astrobaby.cosim.execution import Execution
from astrobaby.cosim.scenario import scenario_from_text

ROOT = Path(__file__).resolve().parents[1]
TARGET_US = 20.0  # extra µs per step isolation may cost


def _builder(path: Path, name: str):
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def build_fmus(out: Path) -> dict[str, Path]:
    ode = _builder(ROOT / "tests" / "fmus" / "build.py", "astrobaby_test_fmus_build").build("ode", 2, out)
    plant = _builder(ROOT / "fmus" / "thruster" / "build.py", "astrobaby_thruster_build").build(2, out)
    return {"ode": ode, "plant": plant}


def scenario_text(which: str, fmu: Path, isolate: bool) -> str:
    if which == "ode":
        comp = f"{{type: fmu, parameters: {{fmu: '{fmu}', start: {{a: 0.1}}, isolate: {str(isolate).lower()}}}}}"
        src = "{type: schedule, parameters: {time: [0], signals: {u: [0.5]}}}"
        return (
            f"name: bench_ode\nstep: 0.001\nstop: {{steps: 1}}\ncomponents:\n  src: {src}\n  m: {comp}\n"
            "connections: [m.u <- src.u]\nrecord: [m.x]\n"
        )
    start = "{mass: 10.0, inertia: [1.0, 2.0, 2.0], max_force: 4.0, max_torque: 0.4, substeps: 4}"
    comp = f"{{type: fmu, parameters: {{fmu: '{fmu}', start: {start}, isolate: {str(isolate).lower()}}}}}"
    src = "{type: schedule, parameters: {time: [0], signals: {u: [[0.2, 0, 0, 0.1]]}}}"
    return (
        f"name: bench_plant\nstep: 0.2\nstop: {{steps: 1}}\ncomponents:\n  src: {src}\n  m: {comp}\n"
        "connections: [m.thrust <- src.u]\n"
    )


class Side:
    """One system set up and stepped once, ready to be timed."""

    def __init__(self, which: str, fmu: Path, isolate: bool):
        built = scenario_from_text(scenario_text(which, fmu, isolate)).build()
        self.refs = built.record
        self.ex = Execution(built.algorithm, scenario_step(which))
        self.ex.initialize()
        self.ex.step()

    def run(self, steps: int) -> float:
        step = self.ex.step
        start = time.perf_counter()
        for _ in range(steps):
            step()
        return time.perf_counter() - start

    def values(self) -> list:
        return [repr(self.ex.value(r)) for r in self.refs]

    def close(self) -> None:
        self.ex.close()


def pipe_round_trip(rounds: int, repeat: int) -> float:
    """µs for one byte to a forked process and back over two pipes, each end blocking in ``read``: what
    waking a sleeping process costs on this machine (the floor of an isolated step without the spin)."""
    r1, w1 = os.pipe()
    r2, w2 = os.pipe()
    pid = os.fork()
    if pid == 0:
        while os.read(r1, 1) == b"x":
            os.write(w2, b"x")
        os._exit(0)
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(rounds):
            os.write(w1, b"x")
            os.read(r2, 1)
        best = min(best, (time.perf_counter() - start) / rounds * 1e6)
    os.write(w1, b"q")
    os.waitpid(pid, 0)
    for fd in (r1, w1, r2, w2):
        os.close(fd)
    return best


def scenario_step(which: str) -> float:
    return 0.001 if which == "ode" else 0.2


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=20000)
    p.add_argument("--repeat", type=int, default=5)
    args = p.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="astrobaby-bench-") as tmp:
        fmus = build_fmus(Path(tmp))
        print(f"{args.steps} steps, best of {args.repeat}, µs per step")
        print(f"{'FMU':<34} {'in-process':>11} {'isolated':>9} {'extra':>7}")
        worst = 0.0
        for which, label in (("ode", "ode test FMU (FMI 2.0)"), ("plant", "C plant FMU (FMI 2.0, 4 substeps)")):
            sides = {iso: Side(which, fmus[which], iso) for iso in (False, True)}
            best = {iso: float("inf") for iso in sides}
            try:
                for _ in range(args.repeat):
                    for iso, side in sides.items():
                        best[iso] = min(best[iso], side.run(args.steps) / args.steps * 1e6)
                assert sides[False].values() == sides[True].values(), "isolated and in-process differ"
            finally:
                for side in sides.values():
                    side.close()
            extra = best[True] - best[False]
            worst = max(worst, extra)
            print(f"{label:<34} {best[False]:>11.2f} {best[True]:>9.2f} {extra:>7.2f}")
        print(f"extra per step: at most {worst:.2f} µs (target ≤ {TARGET_US:g})")
        print(f"a bare pipe round trip, both ends blocking: {pipe_round_trip(args.steps, args.repeat):.2f} µs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
