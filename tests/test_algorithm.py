import numpy as np
import pytest
from slaves import Integrator, euler, integrator

from astrobaby.cosim.algorithm import FixedStepAlgorithm, topological_order
from astrobaby.cosim.errors import ConnectionSpecError, SlaveError, StepError
from astrobaby.cosim.execution import Execution
from astrobaby.cosim.schedule import schedule
from astrobaby.cosim.system import System
from astrobaby.cosim.variables import parse_connection, parse_ref

DT = 0.1


def chain(kind, order=None):
    s = System()
    s.add_slave(schedule("src", {"time": [0], "signals": {"one": [1.0]}}))
    s.add_slave(integrator("i1", {}))
    s.add_slave(integrator("i2", {}))
    s.connect(*parse_connection("i2.u <- i1.x"))
    s.connect(*parse_connection("i1.u <- src.one"))
    return FixedStepAlgorithm(s, kind, order, read=[parse_ref("i2.x")])


def run(alg, n):
    ex = Execution(alg, DT)
    ex.run(n)
    return alg.value(parse_ref("i1.x")), alg.value(parse_ref("i2.x"))


def test_topological_order_puts_sources_first_and_breaks_cycles_by_declaration():
    assert topological_order(["c", "b", "a"], {("a", "b"), ("b", "c")}) == ["a", "b", "c"]
    assert topological_order(["x", "y"], {("x", "y"), ("y", "x")}) == ["x", "y"]


def test_gauss_seidel_passes_end_of_step_values_down_the_order():
    alg = chain("gauss-seidel")
    assert alg.order == ["src", "i1", "i2"]
    n = 10
    x1, x2 = run(alg, n)
    assert x1 == pytest.approx(n * DT)
    # i2 integrates x1 at the end of each step: sum_{k=1..n} k dt * dt
    assert x2 == pytest.approx(DT * DT * n * (n + 1) / 2)


def test_jacobi_passes_start_of_step_values():
    n = 10
    x1, x2 = run(chain("jacobi"), n)
    # i1 sees src at the start of step 0 already (initial exchange), so x1 is the same
    assert x1 == pytest.approx(n * DT)
    assert x2 == pytest.approx(DT * DT * n * (n - 1) / 2)


def test_reverse_gauss_seidel_order_behaves_like_jacobi_for_a_chain():
    n = 10
    _, x2 = run(chain("gauss-seidel", ["i2", "i1", "src"]), n)
    assert x2 == pytest.approx(DT * DT * n * (n - 1) / 2)


def test_element_connections_fill_vectors():
    s = System()
    s.add_slave(schedule("src", {"time": [0], "signals": {"a": [[1.0, 2.0, 3.0]], "b": [5.0]}}))
    s.add_slave(integrator("v", {"size": 3}))
    s.connect(*parse_connection("v.u[2] <- src.a[0]"))
    s.connect(*parse_connection("v.u[0] <- src.b"))
    alg = FixedStepAlgorithm(s, read=[parse_ref("v.x")])
    Execution(alg, 1.0).run(2)
    np.testing.assert_array_equal(alg.value(parse_ref("v.x")), [10.0, 0.0, 2.0])


@pytest.mark.parametrize(
    "text, match",
    [
        ("v.u <- src.a", r"shapes \(3,\) and \(\) differ"),
        ("v.x <- src.a", "is an output, not an input"),
        ("v.u[5] <- src.a", "out of range"),
        ("v.w <- src.a", "has no variable 'w'"),
        ("q.u <- src.a", "no component called 'q'"),
    ],
)
def test_bad_connections_name_both_variables(text, match):
    s = System()
    s.add_slave(schedule("src", {"time": [0], "signals": {"a": [1.0]}}))
    s.add_slave(integrator("v", {"size": 3}))
    with pytest.raises(ConnectionSpecError, match=match) as info:
        s.connect(*parse_connection(text))
    assert text.split(" <- ")[1] in str(info.value)


def test_a_destination_is_connected_once():
    s = System()
    s.add_slave(schedule("src", {"time": [0], "signals": {"a": [[1.0, 2.0, 3.0]]}}))
    s.add_slave(integrator("v", {"size": 3}))
    s.connect(*parse_connection("v.u[1] <- src.a[0]"))
    with pytest.raises(ConnectionSpecError, match="connected already"):
        s.connect(*parse_connection("v.u <- src.a"))
    with pytest.raises(ConnectionSpecError, match="connected already"):
        s.connect(*parse_connection("v.u[1] <- src.a[2]"))


def test_nan_from_a_slave_is_an_error_naming_it_and_slaves_are_terminated():
    s = System()
    s.add_slave(integrator("bad", {"nan_at": 0.3}))
    alg = FixedStepAlgorithm(s, read=[parse_ref("bad.x")])
    ex = Execution(alg, DT)
    with pytest.raises(SlaveError, match=r"bad\.x is not finite at t=0\.3"):
        ex.run(10)
    assert ex.n == 2


def test_a_non_finite_vector_is_shown_on_one_line():
    """numpy wraps a long array over lines; the error is one line (the CLI prints it as it is)."""
    s = System()
    s.add_slave(integrator("bad", {"nan_at": 0.3, "size": 40}))
    alg = FixedStepAlgorithm(s, read=[parse_ref("bad.x")])
    with pytest.raises(SlaveError) as info:
        Execution(alg, DT).run(10)
    assert str(info.value).endswith(f"bad: bad.x is not finite at t=0.3: [{', '.join(['nan'] * 12)}, ...]")


def test_a_non_finite_output_names_the_inputs_it_feeds():
    s = System()
    s.add_slave(integrator("bad", {"nan_at": 0.3}))
    s.add_slave(integrator("g", {}))
    s.add_slave(integrator("h", {"size": 2}))
    s.add_slave(integrator("quiet", {}))
    s.connect(*parse_connection("g.u <- bad.x"))
    s.connect(*parse_connection("h.u[1] <- bad.x"))
    alg = FixedStepAlgorithm(s, order=["bad", "g", "h", "quiet"], read=[parse_ref("quiet.x")])
    with pytest.raises(SlaveError) as info:
        Execution(alg, DT).run(10)
    assert str(info.value).endswith("bad: bad.x is not finite at t=0.3: nan (feeds g.u, h.u[1])")


def test_a_non_finite_vector_names_the_inputs_its_non_finite_elements_feed():
    s = System()
    s.add_slave(integrator("src", {"size": 3}))
    s.add_slave(integrator("g", {}))
    s.add_slave(integrator("h", {}))
    s.connect(*parse_connection("g.u <- src.x[0]"))
    s.connect(*parse_connection("h.u <- src.x[2]"))
    alg = FixedStepAlgorithm(s)
    alg.initialize(0.0)
    s.slaves["src"].x = np.array([0.0, 0.0, np.inf])
    with pytest.raises(SlaveError, match=r"^src\.x is not finite at t=0\.1: \[0, 0, inf\] \(feeds h\.u\)$"):
        alg.read_outputs("src", 0.1)


@pytest.mark.parametrize("kind", ["gauss-seidel", "jacobi"])
def test_every_slave_failing_in_a_step_is_named_in_one_error(kind):
    s = System()
    s.add_slave(euler("e", {"h_max": DT / 10}))  # discards the step
    s.add_slave(integrator("i", {}))
    s.add_slave(integrator("late", {}))  # steps after both failures
    s.connect(*parse_connection("i.u <- e.x"))
    boom = RuntimeError("boom")

    def broken(t, dt):
        raise boom

    s.slaves["i"].step = broken
    alg = FixedStepAlgorithm(s, kind, read=[parse_ref("late.x")])
    ex = Execution(alg, DT)
    with pytest.raises(StepError) as info:
        ex.run(10)
    assert str(info.value) == "step at t=0 with dt=0.1 failed: e returned discard; i: RuntimeError: boom"
    assert info.value.__cause__ is boom
    assert ex.n == 0 and s.slaves["late"].t == pytest.approx(DT)


def test_a_run_keeps_its_setup_out_of_the_collector_and_gives_it_back():
    """While a run steps, what existed after the slaves' setup is frozen (``gc.freeze``: the collector's
    passes no longer walk it); at the end, after an error too, the collector has it back. A host that
    froze objects of its own keeps them frozen: the run leaves its freeze alone."""
    import gc

    seen = []

    class Look(Integrator):
        def step(self, t, dt):
            seen.append(gc.get_freeze_count())
            return super().step(t, dt)

    def system(nan_at=None):
        s = System()
        s.add_slave(Look("probe", integrator("probe", {}).p))
        if nan_at is not None:
            s.add_slave(integrator("bad", {"nan_at": nan_at}))
        return FixedStepAlgorithm(s, read=[parse_ref("probe.x")] + ([parse_ref("bad.x")] if nan_at else []))

    assert gc.get_freeze_count() == 0
    Execution(system(), DT).run(3)
    assert len(seen) == 3 and min(seen) > 0 and gc.get_freeze_count() == 0
    with pytest.raises(SlaveError):
        Execution(system(nan_at=0.2), DT).run(10)
    assert gc.get_freeze_count() == 0
    gc.freeze()  # the host's own
    try:
        host = gc.get_freeze_count()
        seen.clear()
        Execution(system(), DT).run(2)
        assert seen == [host, host] and gc.get_freeze_count() == host
    finally:
        gc.unfreeze()
