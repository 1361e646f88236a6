"""Channel permutation: the honesty check of a learner that must know nothing.

With ``channel_permutation: SEED`` in a scenario, every connection into or out
of a vector variable that a component type declares permutable (the learner's
``percept`` and ``action``) passes through a :class:`Permutation`:
``out[j] = sign[j] * in[perm[j]]``.  Plant and learner are unchanged; the
learner just sees (and drives) its channels in another order, some of them
negated.  The permutations are drawn from the seed and written to the run's
summary, so a test can tell which learner channel is which plant channel.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .slave import Slave, StepStatus, Variable

__all__ = ["Permutation", "draw"]


def draw(rng: np.random.Generator, n: int) -> tuple[list[int], list[float]]:
    """A random permutation of ``n`` channels and random signs."""
    return rng.permutation(n).tolist(), rng.choice([-1.0, 1.0], size=n).tolist()


class Permutation(Slave):
    """``out = sign * in[perm]`` with direct feedthrough (no state)."""

    def __init__(self, name: str, perm: Sequence[int], sign: Sequence[float]):
        self.name = name
        self.perm = np.asarray(perm, dtype=int)
        self.sign = np.asarray(sign, dtype=float)
        n = len(self.perm)
        self._in = np.zeros(n)
        self._vars = [Variable("in", "input", (n,)), Variable("out", "output", (n,), direct_feedthrough=True)]

    def variables(self) -> Sequence[Variable]:
        return self._vars

    def setup(self, start_time: float) -> None:
        self._in[:] = 0.0

    def set(self, values: Mapping[str, Any]) -> None:
        self._in[:] = values["in"]

    def step(self, t: float, dt: float) -> StepStatus:
        return StepStatus.OK

    def get(self, names: Sequence[str]) -> list[Any]:
        return [self.sign * self._in[self.perm] if n == "out" else self._in.copy() for n in names]

    @property
    def can_get_state(self) -> bool:
        return True

    def get_state(self) -> np.ndarray:
        return self._in.copy()

    def set_state(self, state: np.ndarray) -> None:
        self._in[:] = state

    def reset(self, start_time: float) -> None:
        self._in[:] = 0.0
