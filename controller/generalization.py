"""Generalization by the correlation engine (operator G).

Sec. III: "Baby Schemata are ordered by goodness, and a correlation 'engine'
tries to find similarities among the baby schemata. First it tries to see if
some of the values have been kept constant (within a fuzzy region), then it
checks if the bad baby schemata also have this quality. If not it decides that
this is a good characteristic in this class."  "Other relationships that we
check if they were within a fuzzy boundary are the following: addition,
subtraction, multiplication and division of two sensors and deltas of
individual sensors (giving Astro-baby the ability to derive)."

Sec. II-B(2)(b): "we will use only the least sophisticated operator of
generalization: weighted averaging assuming all weights equal to 1" -- the
action of the new schema is the plain mean over the good schemata, and so is
the constant c of a found feature with ``generalization.peak_window`` null.
By default c is then moved to where the goodness of all the schemata peaks
along the feature (:func:`peak`): our departure from the paper, because the
good schemata are few and their mean can sit off that peak.

Features are numbers computed from a schema's mean percept ``x`` and context
``k`` (the same percept ``perception.lag`` steps before): ``x[i]``, ``x[i]+x[j]``,
``x[i]-x[j]``, ``x[i]*x[j]``, ``x[i]/x[j]``, and the delta ``x[i]-k[i]``.
Nothing here knows what a channel means.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, replace
from itertools import combinations

import numpy as np

__all__ = ["Feature", "Finding", "features", "correlate", "peak", "Generalization"]


@dataclass(frozen=True)
class Feature:
    """A number computed from a percept and its context."""

    kind: str  # channel | sum | difference | product | ratio | delta
    channels: tuple[int, ...]

    @property
    def name(self) -> str:
        i = self.channels
        return {
            "channel": lambda: f"x{i[0]}",
            "sum": lambda: f"x{i[0]}+x{i[1]}",
            "difference": lambda: f"x{i[0]}-x{i[1]}",
            "product": lambda: f"x{i[0]}*x{i[1]}",
            "ratio": lambda: f"x{i[0]}/x{i[1]}",
            "delta": lambda: f"dx{i[0]}",
        }[self.kind]()

    @property
    def complexity(self) -> int:
        """1 for a channel, 2 for a delta or a pair."""
        return 1 if self.kind == "channel" else 2

    def values(self, x: np.ndarray, k: np.ndarray) -> np.ndarray:
        """The feature over rows of percepts ``x`` and contexts ``k`` (2-D arrays)."""
        i = self.channels
        if self.kind == "channel":
            return x[:, i[0]]
        if self.kind == "delta":
            return x[:, i[0]] - k[:, i[0]]
        a, b = x[:, i[0]], x[:, i[1]]
        if self.kind == "sum":
            return a + b
        if self.kind == "difference":
            return a - b
        if self.kind == "product":
            return a * b
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(np.abs(b) > 1e-12, a / np.where(b == 0, 1.0, b), np.nan)

    def value(self, x: np.ndarray, k: np.ndarray) -> float:
        """The feature of one percept ``x`` and context ``k`` (1-D arrays): :meth:`values` of one row,
        in plain floats (the same IEEE arithmetic; this is on the learner's hot path)."""
        i, kind = self.channels, self.kind
        a = float(x[i[0]])
        if kind == "channel":
            return a
        if kind == "delta":
            return a - float(k[i[0]])
        b = float(x[i[1]])
        if kind == "sum":
            return a + b
        if kind == "difference":
            return a - b
        if kind == "product":
            return a * b
        return a / b if abs(b) > 1e-12 else math.nan


def features(n: int) -> list[Feature]:
    """Every feature over ``n`` channels, simplest first."""
    out = [Feature("channel", (i,)) for i in range(n)]
    out += [Feature("delta", (i,)) for i in range(n)]
    for i, j in combinations(range(n), 2):
        out += [
            Feature("sum", (i, j)),
            Feature("difference", (i, j)),
            Feature("product", (i, j)),
            Feature("ratio", (i, j)),
            Feature("ratio", (j, i)),
        ]
    return out


@dataclass(frozen=True)
class Finding:
    """Features kept constant (f ≈ c within ± band) in the good schemata and not in the bad."""

    features: tuple[Feature, ...]
    c: tuple[float, ...]
    band: tuple[float, ...]
    good_inside: tuple[float, ...]
    bad_inside: tuple[float, ...]
    n_good: int
    n_bad: int
    #: per feature, the good schemata's mean: c itself unless c was moved to the goodness's peak
    mean: tuple[float, ...]

    @property
    def score(self) -> float:
        return max(g - b for g, b in zip(self.good_inside, self.bad_inside))


@dataclass(frozen=True)
class _Candidate:
    feature: Feature
    c: float
    band: float
    good_inside: float
    bad_inside: float
    mean: float  # the good schemata's mean (c, unless moved to the peak)

    @property
    def score(self) -> float:
        return self.good_inside - self.bad_inside


def correlate(
    x: np.ndarray,
    k: np.ndarray,
    goodness: np.ndarray,
    *,
    fuzzy: float,
    share: float,
    cover: float,
    max_bad_inside: float,
    simplicity: float,
    peak_window: float | None = None,
) -> Finding | None:
    """Look for features kept constant in the good schemata and not in the bad ones.

    For each feature: ``c`` is the mean over the good schemata (G); the fuzzy
    band is the half-width that holds the ``cover`` fraction of the good values
    around ``c``.  The feature is *kept constant* when that band is narrow --
    at most ``fuzzy`` times the feature's standard deviation over all schemata
    -- and a good characteristic when at most ``max_bad_inside`` of the bad
    schemata fall inside it.  Every
    qualifying single channel within ``simplicity`` of the best score is kept
    (the paper's first stage nulls several channels at once); a compound
    feature (a delta or a pair) only when it beats every single channel by
    ``simplicity``.  With ``peak_window``, a chosen feature's ``c`` is then moved to where
    the schemata's goodness peaks (:func:`peak`).  The learner passes the ``generalization``
    settings of the same names (``generalization.fuzzy``, ``generalization.share``, ...).

    Parameters
    ----------
    x, k : ndarray, shape (n_schemata, n_channels)
        Mean percept and context of each schema.
    goodness : ndarray, shape (n_schemata,)
        Mean Δgoodness of each schema.
    share : float
        Fraction of the schemata, by goodness, taken as the good ones (the top)
        and as the bad ones (the bottom).
    """
    order = np.argsort(-goodness, kind="stable")
    m = max(3, int(round(share * len(order))))
    good, bad = order[:m], order[-m:]
    found: list[_Candidate] = []
    for f in features(x.shape[1]):
        v = f.values(x, k)
        if not np.all(np.isfinite(v)):
            continue
        spread = float(np.std(v))
        if spread <= 1e-12:
            continue
        c = float(np.mean(v[good]))  # G: equal-weight averaging
        band = float(np.quantile(np.abs(v[good] - c), cover))
        if band > fuzzy * spread:
            continue
        g_in = float(np.mean(np.abs(v[good] - c) <= band))
        b_in = float(np.mean(np.abs(v[bad] - c) <= band))
        if b_in > max_bad_inside:
            continue
        found.append(_Candidate(f, c, band, g_in, b_in, c))
    if not found:
        return None
    channels = [q for q in found if q.feature.complexity == 1]
    best_channel = max((q.score for q in channels), default=-np.inf)
    compound = max((q for q in found if q.feature.complexity > 1), key=lambda q: q.score, default=None)
    if compound is not None and compound.score > best_channel + simplicity:
        chosen = [compound]
    else:
        chosen = [q for q in channels if q.score >= best_channel - simplicity]
    if peak_window is not None:
        chosen = [_peaked(q, q.feature.values(x, k), goodness, peak_window) for q in chosen]
    return Finding(
        tuple(q.feature for q in chosen),
        tuple(q.c for q in chosen),
        tuple(q.band for q in chosen),
        tuple(q.good_inside for q in chosen),
        tuple(q.bad_inside for q in chosen),
        len(good),
        len(bad),
        tuple(q.mean for q in chosen),
    )


def peak(v: np.ndarray, goodness: np.ndarray, c: float, window: float) -> float | None:
    """Where the goodness of the schemata peaks along a feature: the vertex of the least-squares
    parabola of their mean Δgoodness on the feature's values ``v``, over the schemata within
    ``window`` standard deviations of ``v`` around ``c``; None when that parabola opens upward or
    has too few points.

    The good schemata's mean (the paper's equal-weight averaging) rests on the few schemata at the
    top, and many of those come from a few episodes; the parabola is fitted to every schema in the
    window, so the sides of the goodness curve place its top as well (docs/notebook.md, 2026-12-24).
    """
    spread = float(np.std(v))
    near = np.abs(v - c) <= window * spread
    if int(near.sum()) < 10:
        return None
    u = v[near] - c
    if np.unique(u).size < 3:  # a channel of a few values (a switch, a coarse sensor): no parabola
        return None
    with warnings.catch_warnings():  # few distinct values close together: a poor fit, whose vertex the band checks
        warnings.simplefilter("ignore", np.exceptions.RankWarning)
        curvature, slope, _ = np.polyfit(u, goodness[near], 2)
    if not curvature < 0:
        return None
    return float(c - slope / (2 * curvature))


def _peaked(q: _Candidate, v: np.ndarray, goodness: np.ndarray, window: float) -> _Candidate:
    """``q`` with its c at the goodness's peak (:func:`peak`) where that lies inside its band."""
    top = peak(v, goodness, q.c, window)
    if top is None or abs(top - q.c) > q.band:
        return q
    return replace(q, c=top)  # the mean it was moved from stays


class Generalization:
    """The correlation engine with a learner's ``generalization`` settings, and when it runs: every
    ``generalization.every`` steps after the first ``generalization.random_moves``, over the live
    schemata of the actuator level once there are ``generalization.min_schemata`` of them and fewer
    than ``generalization.max_levels`` levels."""

    def __init__(self, params):
        self.p = params

    def due(self, step: int) -> bool:
        return step > self.p.random_moves and step % self.p.every == 0

    def correlate(self, x: np.ndarray, k: np.ndarray, g: np.ndarray) -> Finding | None:
        """The correlation engine (Sec. II-B(3)) with these settings."""
        p = self.p
        return correlate(
            x,
            k,
            g,
            fuzzy=p.fuzzy,
            share=p.share,
            cover=p.cover,
            max_bad_inside=p.max_bad_inside,
            simplicity=p.simplicity,
            peak_window=p.peak_window,
        )

    def of_schemata(self, schemata: list, depth: int, minimum: int | None = None):
        """``(finding, alive, x, k, g)`` over the live ``schemata`` (percepts, contexts, mean Δgoodness),
        or None when it is not time (too few -- ``minimum``, else ``min_schemata`` -- or ``depth`` levels
        already) or nothing was found."""
        least = minimum or self.p.min_schemata
        if depth >= self.p.max_levels or len(schemata) < least:  # (the live ones are no more than all)
            return None
        alive = [s for s in schemata if not s.killed]
        if len(alive) < least:
            return None
        x = np.array([s.percept for s in alive])
        k = np.array([s.context for s in alive])
        g = np.array([s.stats.mean for s in alive])
        finding = self.correlate(x, k, g)
        return None if finding is None else (finding, alive, x, k, g)
