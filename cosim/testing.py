"""Conformance checks any :class:`~astrobaby.cosim.slave.Slave` must pass.

``check_slave(make)`` is run by the tests over every slave type (schedule,
plant, learner, FMU adapter).  ``make`` builds a fresh slave; ``inputs`` are
values to set before each step.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from .slave import Slave, StepStatus

__all__ = ["check_slave"]


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True)
    return a == b or (a != a and b != b)


def _outputs(slave: Slave) -> dict[str, Any]:
    names = [v.name for v in slave.variables() if v.causality == "output"]
    return dict(zip(names, slave.get(names)))


def check_slave(
    make: Callable[[], Slave],
    inputs: Mapping[str, Any] | None = None,
    dt: float = 0.01,
    steps: int = 5,
    random_outputs: tuple[str, ...] = (),
) -> None:
    """Assert the Slave contract on slaves built by ``make``.

    Checks: variables are declared before setup with valid causality and
    shape; outputs have their declared shapes and are finite; ``get`` keeps the
    order asked for; the same inputs give the same outputs on a fresh slave
    (determinism); ``get_state``/``set_state`` round-trips exactly and
    continuing from a restored state equals continuing from the original;
    ``reset`` returns to the values right after setup -- except
    ``random_outputs``, which carry a random stream (sensor noise) that runs on
    across resets.
    """
    inputs = dict(inputs or {})
    slave = make()
    variables = list(slave.variables())
    assert variables, "a slave declares its variables before setup"
    names = [v.name for v in variables]
    assert len(set(names)) == len(names), f"duplicate variable names: {names}"
    for v in variables:
        assert v.causality in ("parameter", "input", "output", "local"), v
        assert isinstance(v.shape, tuple) and all(isinstance(d, int) and d > 0 for d in v.shape), v

    def run(s: Slave, n: int, t0: float = 0.0) -> list[dict[str, Any]]:
        trace = []
        for k in range(n):
            if inputs:
                s.set(inputs)
            assert s.step(t0 + k * dt, dt) is StepStatus.OK
            trace.append(_outputs(s))
        return trace

    slave.setup(0.0)
    try:
        first = _outputs(slave)
        for v in variables:
            if v.causality == "output":
                value = first[v.name]
                assert np.shape(value) == v.shape, f"{v.name}: shape {np.shape(value)} != {v.shape}"
                if v.type == "real":
                    assert np.all(np.isfinite(value)), f"{v.name} not finite: {value}"
        outs = [v.name for v in variables if v.causality == "output"]
        if len(outs) > 1:
            rev = slave.get(outs[::-1])
            assert all(_same(a, first[n]) for a, n in zip(rev, outs[::-1])), "get() must keep the order asked for"
        trace = run(slave, steps)

        other = make()
        other.setup(0.0)
        try:
            assert all(_same(a[k], b[k]) for a, b in zip(trace, run(other, steps)) for k in a), (
                "two fresh slaves with the same inputs differ"
            )
        finally:
            other.terminate()

        if slave.can_get_state:
            t1 = steps * dt
            state = slave.get_state()
            ahead = run(slave, steps, t1)
            slave.set_state(state)
            again = run(slave, steps, t1)
            for k, (a, b) in enumerate(zip(ahead, again)):
                for n in a:
                    assert _same(a[n], b[n]), f"after set_state, step {k}: {n} differs"
        try:
            slave.reset(0.0)
        except NotImplementedError:
            return
        after = _outputs(slave)
        for n in first:
            if n not in random_outputs:
                assert _same(first[n], after[n]), f"after reset, {n} differs from right after setup"
    finally:
        slave.terminate()
