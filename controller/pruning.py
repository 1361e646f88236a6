"""Bayes-estimator pruning (the paper's case 3).

"LEARNING CURVES", Case 3: "a Bayes estimator is used to rank the
performance of the found schemata. If the Bayes estimator is low then the rule
is eliminated ... Figure 12b shows two curves; the one on the top represents
the total number of schemata that were created and the one on the bottom shows
the total number of schemata that were eliminated".

The estimator: each use of a schema is a Bernoulli trial (success when its
Δgoodness passes the desired threshold).  With a uniform prior the posterior
of the success probability is Beta(1 + s, 1 + f); its mean (s + 1)/(n + 2) is
the Bayes estimate (Laplace's rule).  A schema with at least ``min_trials``
uses whose estimate is below ``threshold`` is killed; one whose estimate
reaches ``promote`` is promoted from baby schema to schema.

A kill eliminates the rule: in the killed schema's situation its command
levels are no longer the typical commands its level decides with
(:meth:`~astrobaby.controller.typical.TypicalActions.bar`; its experiences
stay in the statistics), and it is left out of later generalizations.
"""

from __future__ import annotations

from dataclasses import dataclass

from .schema import Schema

__all__ = ["BayesPruning", "success_estimate"]


def success_estimate(successes: int, trials: int) -> float:
    """Posterior mean of the success probability, Beta(1 + s, 1 + f): (s + 1) / (n + 2)."""
    return (successes + 1.0) / (trials + 2.0)


@dataclass(frozen=True)
class BayesPruning:
    """Judges schemata by the Bayes estimate of their success probability.

    Parameters
    ----------
    enabled : bool
        Whether schemata are killed at all (promotion happens either way).
    threshold : float
        Kill below this estimate.
    promote : float
        Promote at or above this estimate.
    min_trials : int
        Uses before a schema is judged.
    """

    enabled: bool
    threshold: float
    promote: float
    min_trials: int

    def judge(self, schema: Schema) -> str | None:
        """``"killed"``, ``"promoted"`` or None for a schema whose statistics just changed."""
        st = schema.stats
        if schema.killed or st.n < self.min_trials:
            return None
        p = success_estimate(st.successes, st.n)
        if self.enabled and p < self.threshold:
            return "killed"
        if not schema.promoted and p >= self.promote:
            return "promoted"
        return None
