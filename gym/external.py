"""The ``external-input`` component type: the place of a controller whose decisions come from outside.

A :class:`~astrobaby.gym.env.ScenarioEnv` puts it where the scenario's controller was, under the
controller's name, so that every connection of the scenario stays as it is: what fed the
controller's inputs now feeds this slave's inputs (the agent's observation, read with
:meth:`ExternalInput.received`), and what the controller's outputs fed is now fed by the values
an agent set with :meth:`ExternalInput.hold` (its action).  Stepping it does nothing; its outputs
are the held values, zeros until the first ``hold``.

Scenario form (what the env writes; ``astrobaby validate`` accepts it too)::

    learner:
      type: external-input
      parameters:
        inputs: {percept: 3, goal: 0}    # name -> size, 0 for a scalar
        outputs: {action: 2}
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Annotated, Any

import numpy as np
import pydantic

from astrobaby.cosim.params import Params, validate
from astrobaby.cosim.registry import register
from astrobaby.cosim.slave import Slave, StepStatus, Variable

__all__ = ["ExternalInput", "ExternalInputParams", "external_input"]

Size = Annotated[int, pydantic.Field(ge=0)]


class ExternalInputParams(Params):
    """Parameters of an ``external-input`` component."""

    inputs: dict[str, Size] = pydantic.Field(
        default={}, description="Input variables, name -> size (0 for a scalar): what the agent observes."
    )
    outputs: dict[str, Size] = pydantic.Field(
        min_length=1, description="Output variables, name -> size (0 for a scalar): what the agent sets."
    )

    @pydantic.model_validator(mode="after")
    def _distinct(self) -> ExternalInputParams:
        both = sorted(set(self.inputs) & set(self.outputs))
        if both:
            raise ValueError(f"{both}: a name is an input or an output, not both")
        return self


def _zeros(size: int) -> float | np.ndarray:
    return 0.0 if size == 0 else np.zeros(size)


class ExternalInput(Slave):
    """Holds what an agent set and receives what the system sends (see the module docstring)."""

    def __init__(self, name: str, params: ExternalInputParams):
        self.name = name
        self.sizes = {**params.inputs, **params.outputs}
        self._vars = [
            *(
                Variable(k, "input", (n,) if n else (), description="observed by the agent")
                for k, n in params.inputs.items()
            ),
            *(
                Variable(k, "output", (n,) if n else (), description="set by the agent")
                for k, n in params.outputs.items()
            ),
        ]
        self._inputs = {k: _zeros(n) for k, n in params.inputs.items()}
        self._outputs = {k: _zeros(n) for k, n in params.outputs.items()}

    def variables(self) -> Sequence[Variable]:
        return self._vars

    def setup(self, start_time: float) -> None:
        pass

    def set(self, values: Mapping[str, Any]) -> None:
        for k, v in values.items():
            if k not in self._inputs:
                raise KeyError(f"{self.name}: no input called {k!r}")
            self._inputs[k] = float(v) if self.sizes[k] == 0 else np.array(v, dtype=float)

    def hold(self, values: Mapping[str, Any]) -> None:
        """Set outputs by name, held until the next ``hold``; a vector must have its declared size."""
        for k, v in values.items():
            if k not in self._outputs:
                raise KeyError(f"{self.name}: no output called {k!r}")
            size = self.sizes[k]
            value = float(v) if size == 0 else np.array(v, dtype=float).reshape(-1)
            if size and value.shape != (size,):
                raise ValueError(f"{self.name}.{k}: {value.shape[0]} values for a vector of {size}")
            self._outputs[k] = value

    def received(self, names: Sequence[str]) -> list[Any]:
        """The values last set for the inputs ``names`` (copies)."""
        return [self._copy(self._inputs[k]) for k in names]

    def step(self, t: float, dt: float) -> StepStatus:
        return StepStatus.OK

    def get(self, names: Sequence[str]) -> list[Any]:
        try:
            return [self._copy(self._outputs[k] if k in self._outputs else self._inputs[k]) for k in names]
        except KeyError as exc:
            raise KeyError(f"{self.name}: no variable {exc.args[0]!r}") from None

    @staticmethod
    def _copy(v: Any) -> Any:
        return v.copy() if isinstance(v, np.ndarray) else v

    @property
    def can_get_state(self) -> bool:
        return True

    def get_state(self) -> dict:
        return {k: self._copy(v) for k, v in self._outputs.items()}

    def set_state(self, state: dict) -> None:
        self._outputs = {k: self._copy(v) for k, v in state.items()}

    def reset(self, start_time: float) -> None:
        pass


@register("external-input")
def external_input(name: str, parameters: Mapping[str, Any]) -> ExternalInput:
    """Factory of the ``external-input`` component type."""
    return ExternalInput(name, validate(ExternalInputParams, parameters))
