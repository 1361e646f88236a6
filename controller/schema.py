"""Schemata and their statistics.

Sec. II-B(1), eq. (1): a schema is an implication "situation → action" at a
level of resolution, Σ_i = {[s_i(t) → a_i(t), ρ_i], ρ_i}.

Sec. III, *Baby schemata*: "we can create, via abduction, hypotheses (schemata
that do not have enough statistical data collected either to become full
Schemata or to be rejected, we call 'Baby Schemata'). The following is a
'Baby Schema': IF ((percept(n-1)) && (percept(n)) && (delta(goodness) is
desired)) THEN action. The desirable goodness is given by the user as a
threshold."  "If we have two or more Baby Schemata for the same situation,
then the schema with better goodness is applied."

A schema here keeps what it was made of and what happened when it was used:
the number of experiences, their mean Δgoodness (the operator G of Sec.
II-B(2)(b), "weighted averaging assuming all weights equal to 1"), successes
and failures against the desired threshold, and the mean raw percept and
context of its situation -- refined by averaging each time it is re-encountered
("this number is refined every time the same schema is encountered").
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Schema", "Statistics"]


@dataclass
class Statistics:
    """Evidence of one schema: experiences, mean Δgoodness, successes vs the threshold."""

    n: int = 0
    mean: float = 0.0
    successes: int = 0

    def add(self, dgoodness: float, desired: float) -> None:
        self.n += 1
        self.mean += (dgoodness - self.mean) / self.n
        if dgoodness > desired:
            self.successes += 1

    @property
    def failures(self) -> int:
        return self.n - self.successes


@dataclass(eq=False)
class Schema:
    """IF situation THEN action, at one level, with its statistics.

    Attributes
    ----------
    id : int
        Unique within a knowledge base.
    level : int
        The level of resolution it belongs to.
    key : tuple of int
        The finest situation cell (quantized percept, then context).
    action : ndarray
        The actuator command it recommends.
    percept, context : ndarray
        Mean raw percept and context of the experiences it was made of.
    """

    id: int
    level: int
    key: tuple[int, ...]
    action: np.ndarray
    percept: np.ndarray
    context: np.ndarray
    created: int
    stats: Statistics = field(default_factory=Statistics)
    promoted: bool = False
    killed: bool = False
    #: set by the learner: the desired Δgoodness of its level
    desired: float = 0.0
    #: its row in the knowledge base is up to date (cleared by every refinement)
    saved: bool = False

    @property
    def usable(self) -> bool:
        """Alive and its mean Δgoodness still above the desired threshold."""
        return not self.killed and self.stats.mean > self.desired

    @property
    def score(self) -> float:
        """What "better goodness" compares: the mean Δgoodness."""
        return self.stats.mean

    def refine(self, percept: np.ndarray, context: np.ndarray, dgoodness: float) -> None:
        """A re-encounter: the statistics and the situation's numbers are averaged in."""
        self.stats.add(dgoodness, self.desired)
        self.saved = False
        w = 1.0 / self.stats.n
        self.percept += w * (percept - self.percept)
        self.context += w * (context - self.context)
