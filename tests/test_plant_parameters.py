"""plant.parameters and plant.thrusters: validation errors with paths, layouts."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from astrobaby.cosim.errors import ParameterError
from astrobaby.cosim.params import validate
from astrobaby.plant.parameters import RobotParams, thruster_layout
from astrobaby.plant.robot import exudyn_robot
from astrobaby.plant.thrusters import omni_layout, sub_layout


@pytest.mark.parametrize(
    "parameters, path",
    [
        ({"mass": -3}, ("mass",)),
        ({"mass": 0}, ("mass",)),
        ({"masss": 1}, ("masss",)),
        ({"start_position": [1, 2]}, ("start_position",)),
        ({"start_rotation": [1, 2, 3, 4]}, ("start_rotation",)),
        ({"inertia": [1, 2]}, ("inertia",)),
        ({"inertia": [1, 2, 5]}, ("inertia",)),  # triangle inequality
        ({"inertia": [[1, 0.1, 0], [0, 2, 0], [0, 0, 2.5]]}, ("inertia",)),  # not symmetric
        ({"inertia": [[1, 0, 0], [0, -2, 0], [0, 0, 2.5]]}, ("inertia",)),
        ({"substeps": 0}, ("substeps",)),
        ({"beacon": {"velocity": [1, 0, 0], "path": [[0, 0, 0, 0]]}}, ("beacon", "path")),
        ({"beacon": {"path": [[0, 0, 0, 0], [0, 1, 1, 1]]}}, ("beacon", "path")),
        ({"obstacles": [{"center": [0, 0, 0], "radius": -1}]}, ("obstacles", 0, "radius")),
        ({"sensors": {"angles": {"dropout": 1.5}}}, ("sensors", "angles", "dropout")),
        ({"sensors": {"rates": {"noise": -0.1}}}, ("sensors", "rates", "noise")),
        (
            {
                "layout": "custom",
                "channels": [
                    {"name": "a", "nozzles": [{"direction": [1, 0, 0], "max": 1}, {"direction": [0, 2, 0], "max": 1}]}
                ],
            },
            ("channels", 0, "nozzles", 1, "direction"),
        ),
        (
            {"layout": "custom", "channels": [{"name": "a", "nozzles": [{"direction": [1, 0, 0], "max": -1}]}]},
            ("channels", 0, "nozzles", 0, "max"),
        ),
        ({"channels": [{"name": "a", "nozzles": [{"direction": [1, 0, 0], "max": 1}]}]}, ("channels",)),
        ({"layout": "hover"}, ("layout",)),
    ],
)
def test_bad_parameters_name_the_field(parameters, path):
    with pytest.raises(ParameterError) as info:
        exudyn_robot("robot", parameters)
    assert info.value.path == path, info.value.message


def test_custom_layout_needs_channels():
    with pytest.raises(ParameterError, match="needs channels"):
        validate(RobotParams, {"layout": "custom"})


def test_defaults():
    p = validate(RobotParams, {})
    assert (p.mass, p.inertia, p.layout, p.substeps, p.seed) == (10.0, [1.0, 2.0, 2.5], "sub", 10, 0)
    assert_allclose(p.inertia_tensor(), np.diag([1.0, 2.0, 2.5]))


def test_sub_layout_main_is_pure_force_couples_are_pure_torques():
    lay = sub_layout(max_force=2.0, max_torque=0.2, arm=0.5)
    assert lay.names == ["main", "roll", "pitch", "yaw"]
    assert_allclose(lay.B_F, [[2, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]], atol=1e-15)
    assert_allclose(lay.B_T, [[0, 0.2, 0, 0], [0, 0, 0.2, 0], [0, 0, 0, 0.2]], atol=1e-15)
    assert_allclose(lay.lo, [0, -1, -1, -1]) and assert_allclose(lay.hi, [1, 1, 1, 1]) is None
    F, T = lay.wrench(np.array([2.0, -0.5, 0.0, 3.0]))  # clipped to [1, -0.5, 0, 1]
    assert_allclose(F, [2, 0, 0]) and assert_allclose(T, [-0.1, 0, 0.2]) is None


def test_omni_layout():
    lay = omni_layout(max_force=1.0, max_torque=0.3)
    assert_allclose(lay.B_F, np.hstack([np.eye(3), np.zeros((3, 3))]), atol=1e-15)
    assert_allclose(lay.B_T, np.hstack([np.zeros((3, 3)), 0.3 * np.eye(3)]), atol=1e-15)
    assert np.all(lay.lo == -1) and np.all(lay.hi == 1)


def test_custom_layout_from_parameters():
    p = validate(
        RobotParams,
        {
            "layout": "custom",
            "channels": [
                {
                    "name": "side",
                    "range": [0, 1],
                    "nozzles": [{"position": [1, 0, 0], "direction": [0, 1, 0], "max": 2}],
                },
                {
                    "name": "pair",
                    "nozzles": [
                        {"position": [0, 1, 0], "direction": [0, 0, 1], "max": 1},
                        {"position": [0, -1, 0], "direction": [0, 0, -1], "max": 1},
                    ],
                },
            ],
        },
    )
    lay = thruster_layout(p)
    assert lay.names == ["side", "pair"]
    assert_allclose(lay.B_F, [[0, 0], [2, 0], [0, 0]], atol=1e-15)
    assert_allclose(lay.B_T, [[0, 2], [0, 0], [2, 0]], atol=1e-15)  # r x e
    r = exudyn_robot("robot", p.model_dump())
    assert r.variable("thrust").shape == (2,)


def test_shape_error_message():
    with pytest.raises(ParameterError, match="at least 3 items") as info:
        exudyn_robot("robot", {"beacon": {"position": [1, 2]}})
    assert info.value.path == ("beacon", "position")
    with pytest.raises(ParameterError) as info:
        exudyn_robot("robot", {"beacon": {"path": [[0, 1, 2, 3], [1, 2, 3]]}})
    assert info.value.path == ("beacon", "path", 1)
