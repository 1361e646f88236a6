"""Events: how the semantic network grew (Sec. II-B(1)) -- levels created, features found, goals
passed -- and the Bayes estimator's verdicts on schemata.  Kept in order for ``summary.json`` and
written to the knowledge base as they happen."""

from __future__ import annotations

from collections.abc import Callable

__all__ = ["Events"]


class Events:
    """The learner's events, each stamped with the step ``clock()`` gives."""

    def __init__(self, clock: Callable[[], int]):
        self.clock = clock
        self.items: list[dict] = []
        self.kb = None  # a KnowledgeBase to write to, or None

    def __call__(self, kind: str, level: int | None, schema: int | None, **detail) -> None:
        step = self.clock()
        self.items.append({"step": step, "kind": kind, "level": level, "schema": schema, **detail})
        if self.kb is not None:
            self.kb.event(step, kind, level, schema, **detail)

    def found(self, level: int, finding) -> None:
        """One "feature found" event per feature of a finding of the correlation engine."""
        for f, c, m, b, gi, bi in zip(
            finding.features, finding.c, finding.mean, finding.band, finding.good_inside, finding.bad_inside
        ):
            self(
                "feature found",
                level,
                None,
                feature=f.name,
                feature_kind=f.kind,
                channels=list(f.channels),
                c=c,
                good_mean=m,  # the good schemata's mean: c, unless c was moved to the goodness's peak
                band=b,
                good_inside=gi,
                bad_inside=bi,
            )
