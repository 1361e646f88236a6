import numpy as np
import pytest

from astrobaby.cosim.errors import ParameterError
from astrobaby.cosim.schedule import interpolate, schedule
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
