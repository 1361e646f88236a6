"""Multi-rate stepping, step rejection with rollback, algebraic loops."""

import pytest
from slaves import euler, gain, integrator

from astrobaby.cosim.algorithm import FixedStepAlgorithm, Options
from astrobaby.cosim.errors import StepError
from astrobaby.cosim.execution import Execution
from astrobaby.cosim.loops import algebraic_loops
from astrobaby.cosim.system import System
from astrobaby.cosim.variables import parse_connection, parse_ref


def euler_system(h_max, kind="gauss-seidel", min_step=None, **opts):
    s = System()
    s.add_slave(euler("e", {"h_max": h_max}))
    s.add_slave(integrator("i", {}))
    s.connect(*parse_connection("i.u <- e.x"))
    return FixedStepAlgorithm(s, kind, read=[parse_ref("i.x")], options=Options(min_step=min_step, **opts))


def final(alg, dt, n):
    Execution(alg, dt).run(n)
    return alg.value(parse_ref("e.x")), alg.value(parse_ref("i.x"))


def test_a_run_with_rejections_equals_a_run_at_the_small_step():
    rejected = euler_system(h_max=0.025, min_step=0.001)
    small = euler_system(h_max=1.0)
    a = final(rejected, 0.1, 10)
    b = final(small, 0.025, 40)
    assert a == pytest.approx(b, rel=0, abs=1e-15)
    assert rejected.rejected == 10 * (1 + 2)  # 0.1 rejected, then both 0.05 halves
    e = rejected.system.slaves["e"]
    assert e.steps_taken == [0.025] * 40


def test_rejection_below_min_step_is_a_clear_error():
    alg = euler_system(h_max=0.001, min_step=0.01)
    with pytest.raises(StepError, match=r"rejected even at dt=0.0125 \(min_step 0.01\): e returned discard"):
        final(alg, 0.1, 1)


def test_a_discard_without_rollback_says_how_to_enable_it():
    with pytest.raises(StepError, match="e returned discard.*step_rejection.min_step"):
        final(euler_system(h_max=0.01), 0.1, 1)


def test_multi_rate_steps_a_slave_every_k_base_steps():
    s = System()
    s.add_slave(euler("slow", {}))
    s.add_slave(euler("fast", {}))
    alg = FixedStepAlgorithm(s, read=[], options=Options(multiples={"slow": 4}))
    Execution(alg, 0.01).run(8)
    assert s.slaves["slow"].steps_taken == pytest.approx([0.04, 0.04])
    assert s.slaves["fast"].steps_taken == pytest.approx([0.01] * 8)
    assert alg.due(4) == ["slow", "fast"] and alg.due(5) == ["fast"]


def loop_system(iterate):
    s = System()
    s.add_slave(gain("a", {"offset": 1.0}))  # a.y = a.u + 1
    s.add_slave(gain("b", {"gain": 0.5}))  # b.y = 0.5 b.u
    s.connect(*parse_connection("a.u <- b.y"))
    s.connect(*parse_connection("b.u <- a.y"))
    return FixedStepAlgorithm(s, options=Options(iterate_loops=iterate, loop_tolerance=1e-12))


def test_loops_are_found_from_direct_feedthrough():
    alg = loop_system(False)
    assert algebraic_loops(alg.system) == [["a", "b"]]
    chain = System()
    chain.add_slave(gain("a", {}))
    chain.add_slave(integrator("i", {}))  # no feedthrough: no loop
    chain.connect(*parse_connection("i.u <- a.y"))
    chain.connect(*parse_connection("a.u <- i.x"))
    assert algebraic_loops(chain) == []


def test_loops_iterate_to_the_fixed_point():
    alg = loop_system(True)
    Execution(alg, 0.1).run(3)
    assert alg.value(parse_ref("a.y")) == pytest.approx(2.0, abs=1e-11)  # c / (1 - g)
    assert alg.value(parse_ref("b.y")) == pytest.approx(1.0, abs=1e-11)


def test_without_iteration_the_loop_lags():
    alg = loop_system(False)
    Execution(alg, 0.1).run(3)
    assert abs(alg.value(parse_ref("a.y")) - 2.0) > 1e-3


def test_a_diverging_loop_is_reported():
    s = System()
    s.add_slave(gain("a", {"offset": 1.0}))
    s.add_slave(gain("b", {"gain": 2.0}))  # |g| > 1: no convergence
    s.connect(*parse_connection("a.u <- b.y"))
    s.connect(*parse_connection("b.u <- a.y"))
    alg = FixedStepAlgorithm(s, options=Options(iterate_loops=True, loop_iterations=20))
    with pytest.raises(StepError, match="algebraic loop a, b did not converge in 20 iterations"):
        Execution(alg, 0.1).run(1)
