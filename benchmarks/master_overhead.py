"""Overhead of the co-simulation master on a trivial FMU, against raw fmpy and libcosim.

Everything runs on the project's own ``ode`` test FMU (FMI 2.0, ``x' = -a*x + b*u``,
exact solution per step, so the FMU itself costs almost nothing and what is
measured is the master), built into a temporary directory at startup.  Every
instance gets ``a = 0.1`` so that ``x`` stays O(0.1) over the run.

* (a) raw fmpy: ``FMU2Slave`` set up once, then per step ``doStep(t0 + n*h, h)``
  and ``getReal([vr_x])`` -- fmpy's high-level methods, as a user of fmpy writes it;
* (b) our master on the same FMU: a one-component system from a scenario text,
  ``Execution`` + ``FixedStepAlgorithm`` reading ``one.x`` every step (no
  recorder, no progress bar);
* (c) our master on two ``ode`` instances connected ``two.u <- one.y``,
  Gauss-Seidel, reading ``two.x`` every step;
* (c') the same with ``algorithm: jacobi`` -- the scheme libcosim's fixed-step
  algorithm uses, so its final value must agree with (d) to round-off;
* (d) the same 2-FMU system run by libcosim through ``libcosimpy``
  (``CosimExecution.from_step_size``, ``CosimLocalSlave``, ``add_local_slave``,
  ``connect_real_variables``, a last-value observer), ``step(n)``.

Every side is set up and initialized outside the timing and takes one untimed
step first (libcosim initializes on its first step); then ``--steps`` steps are
timed.  Best of ``--repeat`` runs, the sides interleaved so that machine noise
hits all of them.  The final ``x`` values are checked: (a) == (b) exactly,
(d) == (c') to 1e-9 relative, and (d) vs (c) within 1e-2 relative (Jacobi and
Gauss-Seidel differ by O(h)).

Run as ``python benchmarks/master_overhead.py [--steps N] [--h H] [--repeat R] [--profile]``;
``--profile`` also runs (b) and (c) under cProfile and prints where the time goes
(microseconds per step per function).
"""

from __future__ import annotations

import argparse
import cProfile
import importlib.util
import math
import pstats
import sys
import tempfile
import time
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

import astrobaby.cosim.fmu  # noqa: F401  (registers the ``fmu`` component type)
from astrobaby.cosim.execution import Execution
from astrobaby.cosim.scenario import scenario_from_text

ROOT = Path(__file__).resolve().parents[1]
A = 0.1  # decay rate given to every instance
VR = {"a": 2, "u": 4, "x": 5, "y": 7}


def build_fmu(out_dir: Path) -> Path:
    """``tests/fmus/build.py``'s ``build("ode", 2, out_dir)``."""
    path = ROOT / "tests" / "fmus" / "build.py"
    spec = importlib.util.spec_from_file_location("astrobaby_test_fmus_build", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod.build("ode", 2, out_dir)


# --------------------------------------------------------------------------- (a) raw fmpy


class RawFmpy:
    def __init__(self, fmu: Path, h: float):
        md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.unzipdir = extract(str(fmu))
        self.fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName="raw",
        )
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.setReal([self.vr["a"]], [A])
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.h, self.t0, self.n = h, 0.0, 0
        self.x = self.fmu.getReal([self.vr["x"]])[0]

    def run(self, steps: int) -> float:
        fmu, h, t0, vr_x = self.fmu, self.h, self.t0, self.vr["x"]
        n0 = self.n
        start = time.perf_counter()
        for n in range(n0, n0 + steps):
            fmu.doStep(t0 + n * h, h)
            x = fmu.getReal([vr_x])[0]
        elapsed = time.perf_counter() - start
        self.n, self.x = n0 + steps, x
        return elapsed

    def close(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()
        import shutil

        shutil.rmtree(self.unzipdir, ignore_errors=True)


# --------------------------------------------------------------------------- (b), (c) our master


def scenario_text(fmu: Path, two: bool, algorithm: str, h: float) -> str:
    comp = f"{{type: fmu, parameters: {{fmu: '{fmu}', start: {{a: {A}}}}}}}"
    if not two:
        return (
            f"name: bench_one\nstep: {h!r}\nstop: {{steps: 1}}\nalgorithm: {algorithm}\n"
            f"components:\n  one: {comp}\nrecord: [one.x]\n"
        )
    return (
        f"name: bench_two\nstep: {h!r}\nstop: {{steps: 1}}\nalgorithm: {algorithm}\n"
        f"components:\n  one: {comp}\n  two: {comp}\n"
        f"connections:\n  - two.u <- one.y\nrecord: [two.x]\n"
    )


class Master:
    def __init__(self, fmu: Path, two: bool, algorithm: str, h: float):
        built = scenario_from_text(scenario_text(fmu, two, algorithm, h)).build()
        self.ref = built.record[0]
        self.ex = Execution(built.algorithm, h)
        self.ex.initialize()

    def run(self, steps: int) -> float:
        step = self.ex.step
        start = time.perf_counter()
        for _ in range(steps):
            step()
        elapsed = time.perf_counter() - start
        return elapsed

    @property
    def x(self) -> float:
        return self.ex.value(self.ref)

    def close(self) -> None:
        self.ex.close()


# --------------------------------------------------------------------------- (d) libcosim


def libcosim_status() -> str | None:
    """None when libcosimpy can run, else why not."""
    try:
        import libcosimpy  # noqa: F401
        from libcosimpy.CosimExecution import CosimExecution  # noqa: F401
    except Exception as exc:  # not installed, or its shared library does not load
        return f"libcosimpy unavailable: {type(exc).__name__}: {exc}"
    return None


class _CaptureNative:
    """Collect what native code writes to file descriptors 1 and 2 (libcosim logs to stdout) while active."""

    def __enter__(self):
        import os

        sys.stdout.flush()
        sys.stderr.flush()
        self._tmp = tempfile.TemporaryFile(mode="w+b")
        self._saved = [os.dup(1), os.dup(2)]
        os.dup2(self._tmp.fileno(), 1)
        os.dup2(self._tmp.fileno(), 2)
        return self

    def __exit__(self, *exc):
        import os

        for fd, saved in zip((1, 2), self._saved):
            os.dup2(saved, fd)
            os.close(saved)
        self._tmp.seek(0)
        self.lines = self._tmp.read().decode("utf-8", "replace").splitlines()
        self._tmp.close()
        return False


class Libcosim:
    setup_log: list[str] = []

    def __init__(self, fmu: Path, h: float):
        with _CaptureNative() as cap:
            self._setup(fmu, h)
        Libcosim.setup_log = cap.lines

    def _setup(self, fmu: Path, h: float):
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
        from libcosimpy.CosimObserver import CosimObserver
        from libcosimpy.CosimSlave import CosimLocalSlave

        log_output_level(CosimLogLevel.WARNING)
        self.h_ns = round(h * 1e9)
        ex = self.ex = CosimExecution.from_step_size(step_size=self.h_ns)
        self.slaves = [CosimLocalSlave(fmu_path=str(fmu), instance_name=n) for n in ("one", "two")]
        self.one, self.two = (ex.add_local_slave(local_slave=s) for s in self.slaves)
        if min(self.one, self.two) < 0:
            raise RuntimeError(f"add_local_slave failed: {_last_error()}")
        for i in (self.one, self.two):
            if not ex.real_initial_value(slave_index=i, variable_reference=VR["a"], value=A):
                raise RuntimeError(f"real_initial_value failed: {_last_error()}")
        if ex.connect_real_variables(self.one, VR["y"], self.two, VR["u"]) != 0:
            raise RuntimeError(f"connect_real_variables failed: {_last_error()}")
        self.observer = CosimObserver.create_last_value()
        ex.add_observer(observer=self.observer)
        self.n = 0

    def run(self, steps: int) -> float:
        if self.n == 0:  # first step: libcosim initializes the FMUs (and logs)
            with _CaptureNative() as cap:
                ok = self.ex.step(step_count=steps)
            Libcosim.setup_log = Libcosim.setup_log + cap.lines
            if not ok:
                raise RuntimeError(f"libcosim step failed: {_last_error()}")
            self.n += steps
            return math.nan
        start = time.perf_counter()
        ok = self.ex.step(step_count=steps)
        elapsed = time.perf_counter() - start
        if not ok:
            raise RuntimeError(f"libcosim step failed: {_last_error()}")
        self.n += steps
        return elapsed

    @property
    def x(self) -> float:
        return self.observer.last_real_values(slave_index=self.two, variable_references=[VR["x"]])[0]

    @property
    def time(self) -> float:
        return self.ex.status().current_time * 1e-9

    def close(self) -> None:
        del self.ex


def _last_error() -> str:
    try:
        from ctypes import c_char_p

        from libcosimpy._internal import libcosimc, wrap_function

        msg = wrap_function(lib=libcosimc(), funcname="cosim_last_error_message", argtypes=[], restype=c_char_p)()
        return (msg or b"").decode()
    except Exception as exc:
        return f"(no message: {exc})"


# --------------------------------------------------------------------------- driver


def one_run(make, steps: int):
    """Set up, take one untimed step, time ``steps`` steps; returns (µs per step, final x)."""
    side = make()
    try:
        side.run(1)
        us = side.run(steps) / steps * 1e6
        return us, side.x
    finally:
        side.close()


def profile(name: str, make, steps: int, top: int) -> None:
    side = make()
    side.run(1)
    pr = cProfile.Profile()
    pr.enable()
    side.run(steps)
    pr.disable()
    side.close()
    st = pstats.Stats(pr)
    total = sum(v[2] for v in st.stats.values())
    print(
        f"\n--- cProfile of {name}: {steps} steps, {total / steps * 1e6:.2f} us/step under the profiler "
        "(profiler overhead inflates small Python functions) ---"
    )
    print(f"{'tottime us/step':>16} {'cumtime us/step':>16} {'calls/step':>10}  function")
    rows = sorted(st.stats.items(), key=lambda kv: -kv[1][2])[:top]
    for (file, line, fn), (_cc, nc, tt, ct, _) in rows:
        where = f"{Path(file).name}:{line}({fn})" if line else fn
        print(f"{tt / steps * 1e6:16.2f} {ct / steps * 1e6:16.2f} {nc / steps:10.2f}  {where}")


class _Clock:
    """Communication-point counter of one FMU set: the ode FMU checks that ``t`` is its own time."""

    def __init__(self, n: int):
        self.n = n


def _per_call(fn, calls: int, repeat: int, h: float, clock: _Clock | None, ex=None) -> float:
    """Best-of-``repeat`` µs per call of ``fn(t)`` over ``calls`` calls, ``t`` following ``clock``."""
    best = math.inf
    for _ in range(repeat):
        n0 = clock.n if clock is not None else 0
        if ex is not None:
            ex.n = n0
        start = time.perf_counter()
        for k in range(n0, n0 + calls):
            fn(k * h)
        best = min(best, time.perf_counter() - start)
        if clock is not None:
            clock.n = n0 + calls
    return best / calls * 1e6


def breakdown(fmu: Path, h: float, calls: int, repeat: int) -> None:
    """Cost of each layer of the hot path, measured in tight loops (no profiler)."""
    import ctypes

    one = Master(fmu, False, "gauss-seidel", h)
    two = Master(fmu, True, "gauss-seidel", h)
    try:
        alg = one.ex.algorithm
        slave = alg.system.slaves["one"]
        f = slave._fmu
        comp = f.component
        raw_step, raw_get = f._functions["fmi2DoStep"], f._functions["fmi2GetReal"]
        vrs, buf = (ctypes.c_uint * 1)(VR["x"]), (ctypes.c_double * 1)()
        names = ["x"]
        plan = slave._plan(names)
        alg2 = two.ex.algorithm
        s2 = alg2.system.slaves["two"]
        uplan = s2._plan(["u"])
        c1, c2 = _Clock(0), _Clock(0)
        x_vr = VR["x"]
        rows = [  # (what, fn(t), clock, execution)
            ("loop overhead (empty call)", lambda t: None, None, None),
            ("bare ctypes fmi2DoStep(comp, t, h, 0)", lambda t: raw_step(comp, t, h, 0), c1, None),
            ("bare ctypes fmi2GetReal(comp, vrs, 1, buf)", lambda t: raw_get(comp, vrs, 1, buf), None, None),
            ("fmpy FMU2Slave.fmi2DoStep (wrapper + _call)", lambda t: f.fmi2DoStep(comp, t, h, 0), c1, None),
            ("fmpy FMU2Slave.fmi2GetReal (wrapper + _call)", lambda t: f.fmi2GetReal(comp, vrs, 1, buf), None, None),
            ("(a) part: fmpy doStep(t, h)", lambda t: f.doStep(t, h), c1, None),
            ("(a) part: fmpy getReal([vr_x])", lambda t: f.getReal([x_vr]), None, None),
            ("FmuSlave.step(t, h)", lambda t: slave.step(t, h), c1, None),
            ("ValuePlan.get()  [x]", lambda t: plan.get(), None, None),
            ("FmuSlave.get(['x'])", lambda t: slave.get(names), None, None),
            ("FixedStepAlgorithm.read_outputs('one', t)", lambda t: alg.read_outputs("one", t), None, None),
            ("FixedStepAlgorithm.set_inputs('one') (no inputs)", lambda t: alg.set_inputs("one"), None, None),
            ("FixedStepAlgorithm.due(n)", lambda t: alg.due(0), None, None),
            ("FixedStepAlgorithm.iterate_loops(t) (off)", lambda t: alg.iterate_loops(t), None, None),
            ("Execution.done() (no manipulators)", lambda t: one.ex.done(), None, None),
            ("FixedStepAlgorithm._try_step(one, t, h)", lambda t: alg._try_step(alg._ordered, t, h), c1, None),
            ("FixedStepAlgorithm.do_step(t, h, 0)", lambda t: alg.do_step(t, h, 0), c1, None),
            ("(b) Execution.step()", lambda t: one.ex.step(), c1, one.ex),
            ("2 FMUs: ValuePlan.set([u])  [two.u]", lambda t: uplan.set([0.5]), None, None),
            ("2 FMUs: FmuSlave.set({'u': v})", lambda t: s2.set({"u": 0.5}), None, None),
            ("2 FMUs: FixedStepAlgorithm.set_inputs('two')", lambda t: alg2.set_inputs("two"), None, None),
            (
                "2 FMUs: FixedStepAlgorithm.read_outputs('one', t)  [one.y]",
                lambda t: alg2.read_outputs("one", t),
                None,
                None,
            ),
            (
                "2 FMUs: FixedStepAlgorithm.read_outputs('two', t)  [two.x]",
                lambda t: alg2.read_outputs("two", t),
                None,
                None,
            ),
            (
                "2 FMUs: FixedStepAlgorithm._try_step(one, two, t, h)",
                lambda t: alg2._try_step(alg2._ordered, t, h),
                c2,
                None,
            ),
            ("2 FMUs: FixedStepAlgorithm.do_step(t, h, 0)", lambda t: alg2.do_step(t, h, 0), c2, None),
            ("(c) 2 FMUs: Execution.step()", lambda t: two.ex.step(), c2, two.ex),
        ]
        c1.n = one.ex.n
        c2.n = two.ex.n
        print(
            f"\n--- hot-path breakdown: best of {repeat} x {calls} calls, us per call "
            "(includes ~the loop overhead of row 1) ---"
        )
        for what, fn, clock, ex in rows:
            print(f"{_per_call(fn, calls, repeat, h, clock, ex):8.3f}  {what}")
    finally:
        one.close()
        two.close()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--h", type=float, default=1e-3, help="communication step size, s")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--profile", action="store_true", help="also profile (b) and (c) with cProfile")
    ap.add_argument("--top", type=int, default=25, help="rows of each profile")
    ap.add_argument(
        "--breakdown",
        action="store_true",
        help="also time each layer of the hot path (bare ctypes .. Execution.step) in tight loops",
    )
    args = ap.parse_args()
    n, h = args.steps, args.h

    tmp = tempfile.TemporaryDirectory(prefix="astrobaby-bench-")
    fmu = build_fmu(Path(tmp.name))
    missing = libcosim_status()
    sides = {
        "a": lambda: RawFmpy(fmu, h),
        "b": lambda: Master(fmu, False, "gauss-seidel", h),
        "c": lambda: Master(fmu, True, "gauss-seidel", h),
        "cj": lambda: Master(fmu, True, "jacobi", h),
    }
    if missing is None:
        try:
            one_run(lambda: Libcosim(fmu, h), 10)
            sides["d"] = lambda: Libcosim(fmu, h)
        except Exception as exc:
            missing = f"libcosim cannot run the FMU: {type(exc).__name__}: {exc}"

    for make in sides.values():  # warm up (imports, caches, first-call costs)
        one_run(make, min(n, 500))
    us = {k: [] for k in sides}
    xs = {}
    for _ in range(args.repeat):
        for k, make in sides.items():
            t, xs[k] = one_run(make, n)
            us[k].append(t)
    best = {k: min(v) for k, v in us.items()}

    t_end = (n + 1) * h
    x1 = math.exp(-A * t_end)  # one.x (u = 0), exact
    print(
        f"ode-fmi2 FMU, a={A}, h={h:g} s, steps={n} (+1 untimed), repeat={args.repeat}, "
        f"end time {t_end:g} s; best-of-{args.repeat} us per step"
    )
    print(f"(a)  raw fmpy loop (doStep + getReal)             : {best['a']:8.2f} us/step   x = {xs['a']:.15g}")
    print(f"(b)  master, 1 FMU                                : {best['b']:8.2f} us/step   x = {xs['b']:.15g}")
    print(f"(c)  master, 2 FMUs, gauss-seidel                 : {best['c']:8.2f} us/step   two.x = {xs['c']:.15g}")
    print(f"(c') master, 2 FMUs, jacobi                       : {best['cj']:8.2f} us/step   two.x = {xs['cj']:.15g}")
    if "d" in best:
        print(f"(d)  libcosim, 2 FMUs (fixed-step, last-value obs.): {best['d']:8.2f} us/step   two.x = {xs['d']:.15g}")
        if Libcosim.setup_log:
            first = Libcosim.setup_log[0].split("] ", 2)[-1]
            print(
                f"     (libcosim logged {len(Libcosim.setup_log)} line(s) while loading/initializing "
                f"the 2 FMUs, e.g. {first!r})"
            )
    else:
        print(f"(d)  libcosim, 2 FMUs: MISSING -- {missing}")
    print()
    rb = best["b"] / best["a"]
    print(f"(b)/(a)  = {rb:6.3f}   (target <= 1.3: {'ok' if rb <= 1.3 else 'MISSED'})")
    if "d" in best:
        rc, rcj = best["c"] / best["d"], best["cj"] / best["d"]
        print(f"(c)/(d)  = {rc:6.3f}   (target <= 3: {'ok' if rc <= 3 else 'MISSED'})")
        print(f"(c')/(d) = {rcj:6.3f}")
    print()
    checks = [
        ("(a) == (b) exactly", xs["a"] == xs["b"], f"{xs['a']!r} vs {xs['b']!r}"),
        ("(a) == exp(-a t) to 1e-9 rel", abs(xs["a"] - x1) <= 1e-9 * abs(x1), f"{xs['a']!r} vs {x1!r}"),
    ]
    if "d" in best:
        checks += [
            (
                "(d) == (c') to 1e-9 rel (both Jacobi)",
                abs(xs["d"] - xs["cj"]) <= 1e-9 * abs(xs["cj"]),
                f"diff {xs['d'] - xs['cj']:.3g}",
            ),
            (
                "(d) ~ (c) to 1e-2 rel (Jacobi vs Gauss-Seidel, O(h))",
                abs(xs["d"] - xs["c"]) <= 1e-2 * abs(xs["c"]),
                f"diff {xs['d'] - xs['c']:.3g}",
            ),
        ]
    for what, ok, detail in checks:
        print(f"check {what}: {'ok' if ok else 'FAILED'} ({detail})")

    if args.breakdown:
        breakdown(fmu, h, n, args.repeat)
    if args.profile:
        profile("(b) master, 1 FMU", sides["b"], n, args.top)
        profile("(c) master, 2 FMUs, gauss-seidel", sides["c"], n, args.top)
    tmp.cleanup()
    if not all(ok for _, ok, _ in checks):
        sys.exit(1)


if __name__ == "__main__":
    main()
