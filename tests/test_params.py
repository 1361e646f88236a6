"""cosim/params.py: a pydantic failure as one message and the path of its field -- an unknown field
answered with the names valid at that place, the input named once."""

from typing import Literal

import pydantic
import pytest

from astrobaby.cosim import params
from astrobaby.cosim.errors import ParameterError
from astrobaby.cosim.params import Params, first_error, validate


class Inner(Params):
    level: int = 0
    limit: float = 1.0


class Other(Params):
    type: str = ""
    stride: int = 1


class Outer(Params):
    step: float = 0.1
    stop: int = 1
    inner: Inner = Inner()
    maybe: Other | None = None
    named: dict[str, Inner | float] = {}
    items: list[Other] = []
    kind: Literal["a", "b"] = "a"

    @pydantic.field_validator("stop")
    @classmethod
    def _few(cls, v):
        if v > 10:
            raise ValueError(f"at most 10 stops, got {v} stops")
        return v


def error(data) -> tuple[str, tuple]:
    with pytest.raises(pydantic.ValidationError) as exc:
        Outer.model_validate(data)
    return first_error(exc.value, Outer)


@pytest.mark.parametrize(
    "data, path, names",
    [
        ({"stpe": 1}, ("stpe",), {"step", "stop", "inner", "maybe", "named", "items", "kind"}),
        ({"inner": {"levle": 1}}, ("inner", "levle"), {"level", "limit"}),
        ({"maybe": {"strid": 1}}, ("maybe", "strid"), {"type", "stride"}),
        ({"named": {"x": {"limt": 1}}}, ("named", "x", "limt"), {"level", "limit"}),
        ({"items": [{}, {"tpye": "a"}]}, ("items", 1, "tpye"), {"type", "stride"}),
    ],
)
def test_an_unknown_field_is_answered_with_the_fields_of_its_place(data, path, names):
    msg, where = error(data)
    assert where == path
    with pytest.raises(pydantic.ValidationError) as exc:
        Outer.model_validate(data)
    loc = next(e["loc"] for e in exc.value.errors() if e["type"] == "extra_forbidden")
    assert params.fields_at(Outer, loc) == names


def test_a_top_level_typo_is_not_matched_with_a_nested_field():
    """`stpe` at the top: `step` or `stop`, never the nested `type` or `stride`."""
    msg, _ = error({"stpe": 1})
    assert msg == "unknown field (did you mean 'stop' or 'step'?)"
    assert error({"maybe": {"tpye": "x"}})[0] == "unknown field (did you mean 'type'?)"
    assert error({"inner": {"stpe": 1}})[0] == "unknown field"


@pytest.mark.parametrize(
    "data, expected",
    [
        ({"inner": {"level": 5.5}}, "Input should be a valid integer, got 5.5"),
        ({"inner": {"level": "x"}}, "Input should be a valid integer, got 'x'"),
        ({"stop": 12}, "at most 10 stops, got 12 stops"),
        ({"stop": 11}, "at most 10 stops, got 11 stops"),
        ({"items": [{"stride": 1.5}]}, "Input should be a valid integer, got 1.5"),
        ({"kind": "c"}, "Input should be 'a' or 'b', got 'c'"),
    ],
)
def test_the_input_is_named_once(data, expected):
    msg, _ = error(data)
    assert msg == expected
    assert msg.count("got") == 1


def test_a_validator_that_names_the_input_itself_is_left_alone():
    class Positive(Params):
        x: float

        @pydantic.field_validator("x")
        @classmethod
        def _positive(cls, v):
            if v <= 0:
                raise ValueError(f"must be > 0, got {v!r}")
            if v > 10:
                raise ValueError(f"must be at most 10, got {v - 10:g} too much")
            return v

    with pytest.raises(ParameterError, match=r"^must be > 0, got -3\.0$"):
        validate(Positive, {"x": -3.0})
    with pytest.raises(ParameterError, match=r"^must be at most 10, got 12\.0 \(2 too much\)$"):
        validate(Positive, {"x": 12.0})
