"""``summary.csv``: each figure of each case of a sweep over its seeds -- median, range, confidence interval.

Long format, one row per (case, figure) for each figure of :data:`~astrobaby.sweep.tables.FIGURES`,
cases in the order they first appear in ``sweep.csv``.  Columns, in this order: ``case``,
``baseline`` (as in ``sweep.csv``), ``figure``, ``n`` (the runs of the case with status ``ok`` and
a finite value of the figure; the rest are left out), ``median``, ``min``, ``max``, ``ci_low``,
``ci_high``.

The interval is a 95 % (:data:`CONFIDENCE`) bootstrap percentile interval of the median over the
seeds (:func:`median_interval`: ``scipy.stats.bootstrap``, 9999 resamples, the generator seeded
with 0, so the same values give the same interval).  With fewer than two values it is empty; when
all values are equal it is that value.  With a handful of seeds the interval is coarse: it can only
end on values the seeds gave.
"""

from __future__ import annotations

import inspect
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .tables import FIGURES, read_typed_csv, write_table

__all__ = [
    "CONFIDENCE",
    "N_RESAMPLES",
    "COLUMNS",
    "summarize",
    "median_interval",
    "write_summary_csv",
    "read_summary_csv",
]

CONFIDENCE = 0.95
N_RESAMPLES = 9999
COLUMNS = ("case", "baseline", "figure", "n", "median", "min", "max", "ci_low", "ci_high")
_NUMBERS = ("median", "min", "max", "ci_low", "ci_high")


def summarize(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """The rows of ``summary.csv`` for the rows of ``sweep.csv`` (as :func:`.tables.read_sweep_csv` gives them)."""
    out = []
    for case in dict.fromkeys(r["case"] for r in rows):
        runs = [r for r in rows if r["case"] == case]
        ok = [r for r in runs if r.get("status") == "ok"]
        for figure in FIGURES:
            values = np.array([r[figure] for r in ok if r.get(figure) is not None], dtype=float)
            values = values[np.isfinite(values)]
            low, high = median_interval(values)
            some = values.size > 0
            out.append(
                {
                    "case": case,
                    "baseline": runs[0].get("baseline") or "",
                    "figure": figure,
                    "n": int(values.size),
                    "median": float(np.median(values)) if some else None,
                    "min": float(values.min()) if some else None,
                    "max": float(values.max()) if some else None,
                    "ci_low": low,
                    "ci_high": high,
                }
            )
    return out


def median_interval(values: np.ndarray) -> tuple[float | None, float | None]:
    """The :data:`CONFIDENCE` bootstrap percentile interval of the median of ``values`` (finite numbers).

    ``(None, None)`` for fewer than two values; ``(v, v)`` when all values are ``v``.
    """
    values = np.asarray(values, dtype=float)
    if values.size < 2:
        return None, None
    if np.all(values == values[0]):
        return float(values[0]), float(values[0])
    from scipy.stats import bootstrap

    # SciPy >= 1.15 names the generator `rng`; older releases (pyproject allows 1.13) `random_state`
    seed = "rng" if "rng" in inspect.signature(bootstrap).parameters else "random_state"
    result = bootstrap(
        (values,),
        np.median,
        method="percentile",
        confidence_level=CONFIDENCE,
        n_resamples=N_RESAMPLES,
        **{seed: np.random.default_rng(0)},
    )
    return float(result.confidence_interval.low), float(result.confidence_interval.high)


def write_summary_csv(path: Path, rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Write ``summary.csv`` for the rows of ``sweep.csv`` atomically; returns the summary's rows."""
    summary = summarize(rows)
    write_table(path, COLUMNS, [[row[c] for c in COLUMNS] for row in summary])
    return summary


def read_summary_csv(path: Path) -> list[dict[str, Any]]:
    """``summary.csv`` as dicts: ``n`` an int, the statistics floats (None when empty), the rest text."""
    return read_typed_csv(path, ints=("n",), floats=_NUMBERS)
