"""Tests for the project's own test FMUs in tests/fmus (built from C in a tmp dir)."""

from __future__ import annotations

import importlib.util
import math
import sys
import zipfile
from ctypes import byref
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Model,
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Discard,
    fmi2LastSuccessfulTime,
    fmi2Terminated,
)
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

_spec = importlib.util.spec_from_file_location(
    "astrobaby_test_fmus_build", Path(__file__).resolve().parent / "fmus" / "build.py"
)
fmu_build = importlib.util.module_from_spec(_spec)
sys.modules[_spec.name] = fmu_build
_spec.loader.exec_module(fmu_build)

GOOD = [(name, fmi) for name in fmu_build.MODELS for fmi in (2, 3)]


@pytest.fixture(scope="session")
def fmus(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("testfmus")
    return fmu_build.build_all(out)


def fmu(fmus, name, fmi, variant=None) -> str:
    return str(fmus[(name, fmi, variant)])


class Slave:
    """Instantiated raw FMU2Slave / FMU3Slave with captured log messages."""

    def __init__(self, path: str, tmp: Path, *, logging_on: bool = False, instantiate: bool = True):
        self.md = read_model_description(path)
        self.fmi = 2 if self.md.fmiVersion == "2.0" else 3
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.messages: list[tuple[int, str, str]] = []
        unzipdir = extract(path, unzipdir=str(tmp / Path(path).stem))
        cls = FMU2Slave if self.fmi == 2 else FMU3Slave
        self.fmu = cls(
            guid=self.md.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName="inst",
        )
        if instantiate:
            self.instantiate(logging_on)

    def instantiate(self, logging_on: bool = False):
        if self.fmi == 2:

            def log2(env, name, status, category, message):
                self.messages.append((status, category.decode(), message.decode()))

            cb = fmi2CallbackFunctions()
            cb.logger = fmi2CallbackLoggerTYPE(log2)
            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(byref(cb))
            self._cb = cb
            self.fmu.instantiate(callbacks=cb, loggingOn=logging_on)
        else:

            def log3(env, status, category, message):
                self.messages.append((status, category.decode(), message.decode()))

            self.fmu.instantiate(loggingOn=logging_on, logMessage=log3)

    def init(self, start_time=0.0, **values):
        if self.fmi == 2:
            self.fmu.setupExperiment(startTime=start_time)
            self.fmu.enterInitializationMode()
            self.set_real(**values)
            self.fmu.exitInitializationMode()
        else:
            self.fmu.enterInitializationMode(startTime=start_time)
            self.set_real(**values)
            self.fmu.exitInitializationMode()

    def set_real(self, **values):
        if values:
            vrs = [self.vr[k] for k in values]
            (self.fmu.setReal if self.fmi == 2 else self.fmu.setFloat64)(vrs, list(values.values()))

    def get_real(self, *names):
        vrs = [self.vr[k] for k in names]
        return (self.fmu.getReal if self.fmi == 2 else self.fmu.getFloat64)(vrs)

    def step(self, t, h):
        return self.fmu.doStep(t, h)

    def close(self):
        try:
            self.fmu.terminate()
        except Exception:
            pass
        self.fmu.freeInstance()


# ----------------------------------------------------------------------------- build / validate


def test_build_api(tmp_path):
    p = fmu_build.build("loop_a", 3, tmp_path)
    assert p == tmp_path / "loop_a-fmi3.fmu" and p.is_file()
    names = zipfile.ZipFile(p).namelist()
    assert "modelDescription.xml" in names
    assert f"binaries/{fmpy.platform_tuple}/loop_a.so" in names
    p2 = fmu_build.build("loop_a", 2, tmp_path)
    assert f"binaries/{fmpy.platform}/loop_a.so" in zipfile.ZipFile(p2).namelist()
    with pytest.raises(ValueError):  # the model-exchange variants are built from ode only
        fmu_build.build("loop_a", 3, tmp_path, variant="model_exchange_only")
    with pytest.raises(ValueError):
        fmu_build.build("nope", 2, tmp_path)


@pytest.mark.parametrize("name,fmi", GOOD)
def test_validate_good(fmus, name, fmi):
    path = fmu(fmus, name, fmi)
    assert validate_fmu(path) == []
    md = read_model_description(path)
    assert md.fmiVersion == ("2.0" if fmi == 2 else "3.0")
    assert md.coSimulation is not None and md.modelExchange is None
    assert md.coSimulation.canGetAndSetFMUstate
    assert md.defaultExperiment is not None and md.defaultExperiment.stepSize is not None


@pytest.mark.parametrize("fmi", [2, 3])
def test_validate_model_exchange_only(fmus, fmi):
    assert validate_fmu(fmu(fmus, "ode", fmi, "model_exchange_only")) == []


@pytest.mark.parametrize("fmi", [2, 3])
def test_model_structure_feedthrough(fmus, fmi):
    """Direct feedthrough is declared exactly where it exists."""

    def deps(name):
        md = read_model_description(fmu(fmus, name, fmi))
        return {o.variable.name: sorted(d.name for d in o.dependencies) for o in md.outputs}

    assert deps("ode") == {"x": ["x"], "y": ["x"]}  # no input dependency
    assert deps("discard") == {"x": []}
    assert deps("loop_a") == {"y": ["u"]}
    assert deps("loop_b") == {"y": ["u"]}
    ft = deps("feedthrough")
    assert all(ins == [out.replace("_out", "_in")] for out, ins in ft.items() if out != "mat_out")
    if fmi == 3:
        assert ft["mat_out"] == ["real_in"] and ft["vec_out"] == ["vec_in"]


# ----------------------------------------------------------------------------- ode


@pytest.mark.parametrize("fmi", [2, 3])
def test_ode_analytic(fmus, fmi):
    res = simulate_fmu(fmu(fmus, "ode", fmi), output=["x", "y"])
    t = res["time"]
    assert t[-1] == pytest.approx(3.0)
    np.testing.assert_allclose(res["x"], np.exp(-t), rtol=1e-9, atol=0)
    np.testing.assert_allclose(res["y"], res["x"], rtol=0, atol=0)


@pytest.mark.parametrize("fmi", [2, 3])
def test_ode_parameters_and_step_size_independence(fmus, fmi):
    path = fmu(fmus, "ode", fmi)
    sv = {"x0": 2.0, "a": 2.0, "b": 3.0, "u": 1.0}  # x_ss = 1.5
    finals = []
    for h in (0.5, 0.1, 0.01):
        res = simulate_fmu(path, start_values=sv, step_size=h, output_interval=h, stop_time=2.0, output=["x"])
        exact = 1.5 + 0.5 * np.exp(-2.0 * res["time"])
        np.testing.assert_allclose(res["x"], exact, rtol=1e-9)
        finals.append(res["x"][-1])
    assert finals == pytest.approx([finals[0]] * 3, rel=1e-12)


@pytest.mark.parametrize("fmi", [2, 3])
def test_ode_model_exchange_only(fmus, fmi):
    path = fmu(fmus, "ode", fmi, "model_exchange_only")
    md = read_model_description(path)
    assert md.coSimulation is None and md.modelExchange is not None
    assert md.numberOfContinuousStates == 1 and md.numberOfEventIndicators == 0
    res = simulate_fmu(path, fmi_type="ModelExchange", output=["x"])
    np.testing.assert_allclose(res["x"], np.exp(-res["time"]), rtol=1e-6)
    with pytest.raises(Exception, match="not supported"):
        simulate_fmu(path, fmi_type="CoSimulation")


def test_ode_model_exchange_raw(fmus, tmp_path):
    path = fmu(fmus, "ode", 2, "model_exchange_only")
    md = read_model_description(path)
    m = FMU2Model(
        guid=md.guid,
        unzipDirectory=extract(path, unzipdir=str(tmp_path / "me")),
        modelIdentifier=md.modelExchange.modelIdentifier,
    )
    m.instantiate()
    m.setupExperiment(startTime=0)
    m.enterInitializationMode()
    m.setReal([4], [1.0])  # u = 1 -> x' = -x + 1
    m.exitInitializationMode()
    m.newDiscreteStates()
    m.enterContinuousTimeMode()
    x = np.zeros(1)
    dx = np.zeros(1)
    m.getContinuousStates(x.ctypes.data_as(fmpy.fmi2.POINTER(fmpy.fmi2.fmi2Real)), 1)
    assert x[0] == 1.0
    x[0] = 3.0
    m.setContinuousStates(x.ctypes.data_as(fmpy.fmi2.POINTER(fmpy.fmi2.fmi2Real)), 1)
    m.getDerivatives(dx.ctypes.data_as(fmpy.fmi2.POINTER(fmpy.fmi2.fmi2Real)), 1)
    assert dx[0] == -2.0
    assert m.getReal([5, 6, 7]) == [3.0, -2.0, 3.0]
    m.terminate()
    m.freeInstance()


# ----------------------------------------------------------------------------- feedthrough


def test_feedthrough_fmi2(fmus, tmp_path):
    s = Slave(fmu(fmus, "feedthrough", 2), tmp_path)
    vr = s.vr
    f = s.fmu
    f.setupExperiment(startTime=0)
    f.enterInitializationMode()
    f.setReal([vr["real_in"]], [1.25])
    f.setInteger([vr["int_in"]], [-7])
    f.setBoolean([vr["bool_in"]], [True])
    f.setString([vr["string_in"]], ["héllo wörld"])
    # direct feedthrough already in initialization mode
    assert f.getReal([vr["real_out"]]) == [1.25]
    f.exitInitializationMode()
    assert f.getInteger([vr["int_out"]]) == [-7]
    assert f.getBoolean([vr["bool_out"]]) == [True]
    assert f.getString([vr["string_out"]]) == [b"h\xc3\xa9llo w\xc3\xb6rld"]
    f.doStep(0.0, 0.1)
    f.setReal([vr["real_in"]], [-3.5])
    f.setInteger([vr["int_in"]], [2**31 - 1])
    f.setBoolean([vr["bool_in"]], [False])
    f.setString([vr["string_in"]], ["second"])
    # outputs follow the inputs without a step (direct feedthrough)
    assert f.getReal([vr["real_out"]]) == [-3.5]
    assert f.getInteger([vr["int_out"]]) == [2**31 - 1]
    assert f.getBoolean([vr["bool_out"]]) == [False]
    assert f.getString([vr["string_out"]]) == [b"second"]
    with pytest.raises(FMICallException):
        f.setReal([vr["real_out"]], [1.0])  # outputs cannot be set
    with pytest.raises(FMICallException):
        f.getReal([vr["int_out"]])  # wrong type
    s.close()


def test_feedthrough_fmi3(fmus, tmp_path):
    s = Slave(fmu(fmus, "feedthrough", 3), tmp_path)
    vr = s.vr
    f = s.fmu
    md = s.md
    assert {v.name: v.shape for v in md.modelVariables if v.dimensions} == {
        "vec_in": (3,),
        "vec_out": (3,),
        "mat_out": (2, 3),
    }
    # n can only be changed in configuration mode, and only to 1..8
    with pytest.raises(FMICallException):
        f.setUInt64([vr["n"]], [5])
    f.enterConfigurationMode()
    with pytest.raises(FMICallException):
        f.setUInt64([vr["n"]], [9])
    f.setUInt64([vr["n"]], [5])
    f.exitConfigurationMode()
    assert f.getUInt64([vr["n"]]) == [5]

    f.enterInitializationMode(startTime=0.0)
    f.setFloat64([vr["real_in"]], [2.0])
    f.setFloat32([vr["float32_in"]], [0.5])
    f.setInt32([vr["int_in"]], [-42])
    f.setInt64([vr["int64_in"]], [-(2**62)])
    f.setUInt8([vr["uint8_in"]], [255])
    f.setBoolean([vr["bool_in"]], [True])
    f.setString([vr["string_in"]], ["fmi3"])
    f.setFloat64([vr["vec_in"]], [1.0, 2.0, 3.0, 4.0, 5.0])
    with pytest.raises(FMICallException):
        f.setFloat64([vr["vec_in"]], [1.0, 2.0, 3.0])  # wrong number of values for n=5
    f.exitInitializationMode()

    def check(real, f32, i32, i64, u8, b, st, vec):
        assert f.getFloat64([vr["real_out"]]) == [real]
        assert f.getFloat32([vr["float32_out"]]) == [f32]
        assert f.getInt32([vr["int_out"]]) == [i32]
        assert f.getInt64([vr["int64_out"]]) == [i64]
        assert f.getUInt8([vr["uint8_out"]]) == [u8]
        assert f.getBoolean([vr["bool_out"]]) == [b]
        assert f.getString([vr["string_out"]]) == [st]
        assert f.getFloat64([vr["vec_out"]], nValues=len(vec)) == vec
        mat = f.getFloat64([vr["mat_out"]], nValues=6)
        assert mat == [real * (i + 1) + j for i in range(2) for j in range(3)]
        # several variables in one call, values concatenated
        assert f.getFloat64([vr["real_out"], vr["vec_out"]], nValues=1 + len(vec)) == [real] + vec

    check(2.0, 0.5, -42, -(2**62), 255, True, "fmi3", [1.0, 2.0, 3.0, 4.0, 5.0])
    _, terminate, early, last = f.doStep(0.0, 0.25)
    assert not terminate and not early and last == 0.25
    f.setFloat64([vr["real_in"]], [-1.5])
    f.setFloat32([vr["float32_in"]], [-0.25])
    f.setInt32([vr["int_in"]], [7])
    f.setInt64([vr["int64_in"]], [2**63 - 1])
    f.setUInt8([vr["uint8_in"]], [0])
    f.setBoolean([vr["bool_in"]], [False])
    f.setString([vr["string_in"]], [""])
    f.setFloat64([vr["vec_in"]], [5.0, 4.0, 3.0, 2.0, 1.0])
    check(-1.5, -0.25, 7, 2**63 - 1, 0, False, "", [5.0, 4.0, 3.0, 2.0, 1.0])
    with pytest.raises(FMICallException):
        f.getFloat64([vr["vec_out"]], nValues=3)
    # reconfiguration in step mode: n back to 2
    f.enterConfigurationMode()
    f.setUInt64([vr["n"]], [2])
    f.exitConfigurationMode()
    assert f.getFloat64([vr["vec_out"]], nValues=2) == [5.0, 4.0]
    s.close()


def test_feedthrough_simulate_fmi3_defaults(fmus):
    res = simulate_fmu(fmu(fmus, "feedthrough", 3), start_values={"real_in": 2.0})
    assert res["real_out"][-1] == 2.0
    assert res["vec_out"].shape[1:] == (3,)
    np.testing.assert_array_equal(res["mat_out"][-1], [[2.0, 3.0, 4.0], [4.0, 5.0, 6.0]])


# ----------------------------------------------------------------------------- discard


@pytest.mark.parametrize("fmi", [2, 3])
def test_discard(fmus, tmp_path, fmi):
    s = Slave(fmu(fmus, "discard", fmi), tmp_path)
    assert float(s.md.defaultExperiment.stepSize) <= 0.05
    s.init()
    with pytest.raises(FMICallException) as e:
        s.step(0.0, 0.1)
    assert e.value.status == fmi2Discard
    assert any(st == 2 and "exceeds h_max" in msg for st, _, msg in s.messages)  # logged even with loggingOn=False
    assert s.get_real("x", "time") == [0.0, 0.0]  # untouched
    if fmi == 2:
        assert not s.fmu.getBooleanStatus(fmi2Terminated)  # not terminated: master may retry
        assert s.fmu.getRealStatus(fmi2LastSuccessfulTime) == 0.0
    # retry with h/2 (== h_max) succeeds: one Euler step with u = 1
    s.step(0.0, 0.05)
    assert s.get_real("x") == [0.05]
    # Euler: x += u*h with the input held at its value at the start of the step
    s.set_real(u=2.0)
    s.step(0.05, 0.025)
    s.set_real(u=-4.0)
    s.step(0.075, 0.05)
    assert s.get_real("x")[0] == pytest.approx(0.05 + 2.0 * 0.025 - 4.0 * 0.05, abs=1e-15)
    # h_max is tunable
    s.set_real(h_max=1.0)
    s.step(0.125, 0.5)
    assert s.get_real("time") == [0.625]
    s.close()


@pytest.mark.parametrize("fmi", [2, 3])
def test_discard_rollback_and_retry(fmus, tmp_path, fmi):
    s = Slave(fmu(fmus, "discard", fmi), tmp_path)
    s.init()
    s.step(0.0, 0.05)
    state = s.fmu.getFMUstate() if fmi == 2 else s.fmu.getFMUState()
    with pytest.raises(FMICallException):
        s.step(0.05, 0.08)
    (s.fmu.setFMUstate if fmi == 2 else s.fmu.setFMUState)(state)
    s.step(0.05, 0.04)
    s.step(0.09, 0.04)
    assert s.get_real("x", "time") == pytest.approx([0.13, 0.13], abs=1e-15)
    (s.fmu.freeFMUstate if fmi == 2 else s.fmu.freeFMUState)(state)
    s.close()


@pytest.mark.parametrize("fmi", [2, 3])
def test_discard_simulate_depends_on_step(fmus, fmi):
    # with a time-varying input the single Euler step makes the result step-size dependent
    path = fmu(fmus, "discard", fmi)
    sig = np.array([(0.0, 0.0), (1.0, 1.0)], dtype=[("time", float), ("u", float)])  # u = t
    r1 = simulate_fmu(path, input=sig, step_size=0.05, output_interval=0.05)
    r2 = simulate_fmu(path, input=sig, step_size=0.01, output_interval=0.01)
    assert r1["x"][-1] == pytest.approx(sum(0.05 * k * 0.05 for k in range(20)), rel=1e-9)
    assert r2["x"][-1] == pytest.approx(sum(0.01 * k * 0.01 for k in range(100)), rel=1e-9)
    if fmi == 3:  # fmpy raises on fmi3Discard ...
        with pytest.raises(FMICallException):
            simulate_fmu(path, step_size=0.1, output_interval=0.1)
    # ... but for FMI 2 fmpy's simulate_fmu retries a discarded step forever while
    # fmi2Terminated is false (which is correct here: the state is untouched), so don't call it


# ----------------------------------------------------------------------------- FMU state


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("name", ["ode", "discard"])
def test_fmu_state_roundtrip(fmus, tmp_path, name, fmi):
    s = Slave(fmu(fmus, name, fmi), tmp_path)
    s.init()
    t, h = 0.0, 0.05
    for _ in range(5):
        s.step(t, h)
        t += h
    get = s.fmu.getFMUstate if fmi == 2 else s.fmu.getFMUState
    put = s.fmu.setFMUstate if fmi == 2 else s.fmu.setFMUState
    free = s.fmu.freeFMUstate if fmi == 2 else s.fmu.freeFMUState
    ser = s.fmu.serializeFMUstate if fmi == 2 else s.fmu.serializeFMUState
    deser = s.fmu.deSerializeFMUstate if fmi == 2 else s.fmu.deserializeFMUState
    state = get()
    t0 = t

    def run():
        tt, xs = t0, []
        for k in range(6):
            s.set_real(u=math.sin(k))
            s.step(tt, h)
            tt += h
            xs.append(s.get_real("x", "time"))
        return xs

    first = run()
    put(state)
    assert s.get_real("time") == [pytest.approx(t0)]
    second = run()
    assert first == second
    # serialized state works as well
    blob = ser(state)
    state2 = deser(blob)
    put(state2)
    assert run() == first
    free(state)
    free(state2)
    # reset returns to the start values
    s.fmu.reset()
    s.init()
    assert s.get_real("x") == [1.0 if name == "ode" else 0.0]
    s.close()


# ----------------------------------------------------------------------------- loop pair


@pytest.mark.parametrize("fmi", [2, 3])
def test_loop_pair_alone(fmus, tmp_path, fmi):
    a = Slave(fmu(fmus, "loop_a", fmi), tmp_path)
    b = Slave(fmu(fmus, "loop_b", fmi), tmp_path)
    a.init()
    b.init()
    assert a.get_real("y") == [1.0] and b.get_real("y") == [0.0]
    a.set_real(u=3.0)
    b.set_real(u=4.0)
    assert a.get_real("y") == [4.0] and b.get_real("y") == [2.0]
    a.step(0.0, 0.1)
    b.step(0.0, 0.1)
    assert a.get_real("y") == [4.0] and b.get_real("y") == [2.0]
    # Gauss-Seidel on the loop a.u <- b.y, b.u <- a.y converges to a.y = c/(1-g) = 2
    ya = 0.0
    for _ in range(60):
        b.set_real(u=ya)
        a.set_real(u=b.get_real("y")[0])
        ya = a.get_real("y")[0]
    assert ya == pytest.approx(2.0, abs=1e-12)
    assert b.get_real("y")[0] == pytest.approx(1.0, abs=1e-12)
    a.close()
    b.close()


@pytest.mark.parametrize("fmi", [2, 3])
def test_loop_simulate(fmus, fmi):
    ra = simulate_fmu(fmu(fmus, "loop_a", fmi), start_values={"u": 1.0, "c": 2.0})
    rb = simulate_fmu(fmu(fmus, "loop_b", fmi), start_values={"u": 3.0})
    assert np.all(ra["y"] == 3.0) and np.all(rb["y"] == 1.5)


# ----------------------------------------------------------------------------- logging


@pytest.mark.parametrize("fmi", [2, 3])
def test_logging_honours_logging_on(fmus, tmp_path, fmi):
    quiet = Slave(fmu(fmus, "ode", fmi), tmp_path / "q", logging_on=False)
    quiet.init()
    quiet.step(0.0, 0.1)
    quiet.close()
    assert quiet.messages == []
    loud = Slave(fmu(fmus, "ode", fmi), tmp_path / "l", logging_on=True)
    loud.init()
    loud.step(0.0, 0.1)
    assert any("DoStep" in msg and cat == "logEvents" for _, cat, msg in loud.messages)
    # switched off at runtime
    n = len(loud.messages)
    loud.fmu.setDebugLogging(False, [])
    loud.step(0.1, 0.1)
    assert len(loud.messages) == n
    # errors are always reported
    with pytest.raises(FMICallException):
        loud.step(5.0, 0.1)  # wrong communication point
    assert loud.messages[-1][0] == 3 and "does not match" in loud.messages[-1][2]
    loud.close()


# ----------------------------------------------------------------------------- broken variants


@pytest.mark.parametrize("fmi", [2, 3])
def test_guid_mismatch(fmus, tmp_path, fmi):
    path = fmu(fmus, "ode", fmi, "guid_mismatch")
    assert validate_fmu(path) == []  # the XML itself is fine
    s = Slave(path, tmp_path, instantiate=False)
    with pytest.raises(Exception, match="[Ff]ailed to instantiate"):
        s.instantiate()
    assert any(st == 3 and "expected" in msg and s.md.guid in msg for st, _, msg in s.messages)
    with pytest.raises(Exception, match="[Ff]ailed to instantiate"):  # fmpy raises a bare Exception
        simulate_fmu(path)


@pytest.mark.parametrize("fmi", [2, 3])
def test_fail_instantiate(fmus, tmp_path, fmi):
    path = fmu(fmus, "ode", fmi, "fail_instantiate")
    s = Slave(path, tmp_path, instantiate=False)
    with pytest.raises(Exception, match="[Ff]ailed to instantiate"):
        s.instantiate()
    assert any(st == 3 and "on purpose" in msg for st, _, msg in s.messages)


@pytest.mark.parametrize("fmi", [2, 3])
def test_no_binary(fmus, tmp_path, fmi):
    path = fmu(fmus, "ode", fmi, "no_binary")
    read_model_description(path)  # the model description is fine
    platform = fmpy.platform if fmi == 2 else fmpy.platform_tuple
    assert platform not in fmpy.supported_platforms(path)
    with pytest.raises(Exception, match="Cannot find shared library"):
        Slave(path, tmp_path)
    with pytest.raises(Exception, match="not supported"):
        simulate_fmu(path, remote_platform=None)


@pytest.mark.parametrize("fmi", [2, 3])
def test_no_model_description(fmus, fmi):
    path = fmu(fmus, "ode", fmi, "no_model_description")
    assert "modelDescription.xml" not in zipfile.ZipFile(path).namelist()
    with pytest.raises(KeyError, match="modelDescription.xml"):
        read_model_description(path)


@pytest.mark.parametrize("fmi", [2, 3])
def test_not_a_zip(fmus, fmi):
    path = fmu(fmus, "ode", fmi, "not_a_zip")
    with pytest.raises(zipfile.BadZipFile):
        read_model_description(path)


@pytest.mark.parametrize("fmi", [2, 3])
def test_fmi1(fmus, fmi):
    path = fmu(fmus, "ode", fmi, "fmi1")
    md = read_model_description(path)
    assert md.fmiVersion == "1.0"
    with pytest.raises(AttributeError, match="undefined symbol"):
        simulate_fmu(path)  # the binary has no FMI 1.0 entry points


def test_bad_fmu_not_zip_simulate(fmus):
    with pytest.raises(zipfile.BadZipFile):
        simulate_fmu(fmu(fmus, "ode", 2, "not_a_zip"))
