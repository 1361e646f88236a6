import numpy as np
import pytest

from astrobaby.cosim.errors import ParameterError
from astrobaby.cosim.schedule import interpolate, nonfinite_row, schedule
from astrobaby.cosim.testing import check_slave

T = np.array([0.0, 1.0, 1.0, 3.0])
V = np.array([[0.0], [10.0], [20.0], [40.0]])


@pytest.mark.parametrize("t, expect", [(-1, 0), (0, 0), (0.5, 0), (1.0, 20), (2.0, 20), (3.0, 40), (9, 40)])
def test_step_interpolation_holds_and_takes_the_row_after_an_event(t, expect):
    assert interpolate(t, T, V, linear=False)[0] == expect


@pytest.mark.parametrize("t, expect", [(-1, 0), (0.5, 5), (1.0, 20), (2.0, 30), (3.0, 40), (5, 40)])
def test_linear_interpolation(t, expect):
    assert interpolate(t, T, V, linear=True)[0] == pytest.approx(expect)


def test_schedule_is_a_slave():
    params = {"interpolation": "linear", "time": [0, 1], "signals": {"u": [[0, 1], [1, 3]], "k": [0, 1]}}
    check_slave(lambda: schedule("s", params))


@pytest.mark.parametrize(
    "params, path",
    [
        ({"time": [0, 1], "signals": {"u": [1]}}, ()),
        ({"time": [1, 0], "signals": {"u": [1, 2]}}, ()),
        ({"time": [0], "signals": {"u": [1]}, "interp": "step"}, ("interp",)),
        ({"time": [0], "signals": {"u": [1]}, "interpolation": "cubic"}, ("interpolation",)),
    ],
)
def test_bad_tables_are_refused(params, path):
    with pytest.raises(ParameterError) as info:
        schedule("s", params)
    assert info.value.path == path


@pytest.mark.parametrize(
    ("params", "path", "message"),
    [
        (
            {"time": [0, 1, 2], "signals": {"k": [0.0, 1.0, 2.0], "u": [[0, 0], [0, float("nan")], [1, 1]]}},
            ("signals", "u", 1),
            "row 1 at t=1 s is not finite, got [0, nan]",
        ),
        ({"time": [0, 0.5], "signals": {"k": [0.0, float("-inf")]}}, ("signals", "k", 1), "row 1 at t=0.5 s"),
        ({"time": [0, float("nan")], "signals": {"k": [0.0, 1.0]}}, ("time", 1), "row 1 (after t=0 s): the time"),
    ],
)
def test_a_non_finite_row_is_named_by_its_index_and_time(params, path, message):
    with pytest.raises(ParameterError) as info:
        schedule("s", params)
    assert info.value.path == path
    assert str(info.value).startswith(message)


def test_nonfinite_row_leaves_other_faults_to_the_model():
    assert nonfinite_row([0, 1], {"u": [1.0, 2.0]}) is None
    assert nonfinite_row("x", {"u": "y"}) is None
    assert nonfinite_row([0, "a"], {"u": [1.0, float("nan")]}) == (("signals", "u", 1), "row 1 is not finite, got nan")


def test_a_non_finite_row_in_a_scenario_is_named_at_its_line(tmp_path, capsys):
    from astrobaby.cosim.cli import main

    path = tmp_path / "s.yaml"
    path.write_text(
        "name: t\nstep: 0.1\nstop: {steps: 10}\ncomponents:\n  sched:\n    type: schedule\n    parameters:\n"
        "      time: [0, 1, 2]\n      signals:\n        u:\n          - [0, 0]\n          - [0, .nan]\n          - [1, 1]\n"
    )
    assert main(["validate", str(path)]) == 2
    assert capsys.readouterr().err == (
        f"astrobaby: error: {path}:12: components.sched.parameters.signals.u[1]: row 1 at t=1 s is not finite, "
        "got [0, nan]\n"
    )
