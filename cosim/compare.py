"""Compare a result CSV with a reference CSV by the FMI Cross-Check rule.

The rule is the one FMPy applies to the fmi-cross-check repository
(``fmpy.cross_check.validate_signal``; ``fmpy.util.validate_signal`` is its
older twin):

1. the reference is resampled on ``num`` = 1000 evenly spaced times over its own
   time span (linear interpolation; a repeated time row is a jump);
2. a band is built around it: at each of those times the minimum and maximum of
   the resampled reference over ``dx`` = 21 neighbouring samples (a horizontal
   tolerance of about ±1 % of the span, which is what lets a result whose event
   is slightly early or late pass), widened by ``epsilon`` = 10 % of the
   resampled reference's range; when the reference is constant, by 10 % of its
   absolute value, or by 0.5 when it is constantly zero;
3. the band is interpolated at the result's sample times; samples outside the
   reference's time span are not judged;
4. a signal passes when at least 90 % of the judged samples lie inside the band.

Files: the first row names the columns, ``time`` first, then exact variable
names (``a.b[2]``, ``der(x)``; double quotes allowed, needed when a name holds
a comma); every other row holds numbers; time never decreases.
"""

from __future__ import annotations

import argparse
import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import ScenarioError

__all__ = [
    "BandCheck",
    "SignalComparison",
    "Comparison",
    "band_check",
    "read_signals",
    "compare",
    "cmd_compare",
]


@dataclass(frozen=True, eq=False)
class BandCheck:
    """Outcome of :func:`band_check` for one signal.

    Attributes
    ----------
    passed : bool
        ``fraction_inside >= required`` (and at least one judged sample).
    fraction_inside : float
        Fraction of the judged result samples inside the band, 0..1.
    n_samples : int
        Result samples judged (those within the reference's time span).
    n_outside : int
        Judged samples outside the band (non-finite values count as outside).
    max_deviation : float
        Largest distance of a judged sample outside the band, in signal units;
        0 when all are inside, ``inf`` when a value is not finite.
    epsilon : float
        Vertical widening of the band, in signal units.
    t_band, y_min, y_max : numpy.ndarray
        The band: times in s, lower and upper limits in signal units.
    """

    passed: bool
    fraction_inside: float
    n_samples: int
    n_outside: int
    max_deviation: float
    epsilon: float
    t_band: np.ndarray = field(repr=False)
    y_min: np.ndarray = field(repr=False)
    y_max: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class SignalComparison:
    """One reference signal compared with the result.

    Attributes
    ----------
    name : str
        Variable name as in the reference's header.
    passed : bool
        Whether the signal lies inside the band often enough.
    fraction_inside : float
        Fraction of judged samples inside the band, 0..1 (0 when missing).
    n_samples : int
        Result samples judged (0 when missing).
    max_deviation : float
        Largest excess outside the band in signal units (``nan`` when missing).
    reason : str
        Why it failed, ``""`` when it passed.
    """

    name: str
    passed: bool
    fraction_inside: float
    n_samples: int
    max_deviation: float
    reason: str = ""


@dataclass(frozen=True)
class Comparison:
    """A result compared with a reference, signal by signal (see :func:`compare`)."""

    signals: list[SignalComparison]
    result: Path | None = None
    reference: Path | None = None

    @property
    def passed(self) -> bool:
        """True when every compared signal passed."""
        return all(s.passed for s in self.signals)

    def table(self) -> str:
        """Fixed-width table, one row per signal, and a final verdict line."""
        width = max([len("signal")] + [len(s.name) for s in self.signals])
        lines = [f"{'signal':<{width}}  {'samples':>7}  {'% inside':>8}  {'max excess':>10}  result"]
        for s in self.signals:
            excess = "-" if math.isnan(s.max_deviation) else f"{s.max_deviation:.4g}"
            verdict = "PASS" if s.passed else f"FAIL ({s.reason})"
            lines.append(
                f"{s.name:<{width}}  {s.n_samples:>7d}  {100 * s.fraction_inside:>8.1f}  {excess:>10}  {verdict}"
            )
        files = f" ({self.result} vs {self.reference})" if self.result is not None else ""
        failed = [s.name for s in self.signals if not s.passed]
        if failed:
            lines.append(
                f"FAIL: {len(failed)} of {len(self.signals)} signals outside the band: {', '.join(failed)}{files}"
            )
        else:
            lines.append(f"PASS: {len(self.signals)} of {len(self.signals)} signals inside the band{files}")
        return "\n".join(lines)


def _resample(x: np.ndarray, t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Piecewise-linear ``y(t)`` at ``x`` (inside ``t``'s span), right-continuous at repeated times."""
    if len(t) == 1:
        return np.full(len(x), y[0], dtype=float)
    i = np.clip(np.searchsorted(t, x, side="right"), 1, len(t) - 1)
    t0, t1, y0, y1 = t[i - 1], t[i], y[i - 1], y[i]
    dt = t1 - t0
    s = np.divide(x - t0, dt, out=np.ones(len(x)), where=dt > 0)
    return y0 + s * (y1 - y0)


def band_check(t_res, y_res, t_ref, y_ref, rel=0.1, abs_zero=0.5, required=0.9, *, num=1000, dx=21) -> BandCheck:
    """Check a result signal against the band around a reference signal.

    Parameters
    ----------
    t_res, y_res : array_like
        Result sample times (s, non-decreasing) and values (signal units).
    t_ref, y_ref : array_like
        Reference sample times (s, non-decreasing; a repeated time is a jump)
        and finite values.
    rel : float
        Band half-width as a fraction of the reference's range (of its absolute
        value when it is constant).
    abs_zero : float
        Band half-width in signal units when the reference is constantly zero.
    required : float
        Fraction of judged samples that must lie inside the band.
    num : int
        Samples of the band over the reference's time span.
    dx : int
        Horizontal width of the band's min/max window, in band samples.

    Returns
    -------
    BandCheck
    """
    t_res, y_res = np.asarray(t_res, dtype=float), np.asarray(y_res, dtype=float)
    t_ref, y_ref = np.asarray(t_ref, dtype=float), np.asarray(y_ref, dtype=float)
    if t_res.shape != y_res.shape or t_ref.shape != y_ref.shape or t_ref.ndim != 1 or len(t_ref) == 0:
        raise ValueError("band_check: times and values must be 1-D arrays of equal length, reference non-empty")
    if not (rel >= 0 and abs_zero > 0 and 0 < required <= 1 and num >= 2 and dx >= 1):
        raise ValueError(
            f"band_check: bad tolerances rel={rel}, abs_zero={abs_zero}, required={required}, num={num}, dx={dx}"
        )

    t_band = np.linspace(t_ref[0], t_ref[-1], num)
    y_band = _resample(t_band, t_ref, y_ref)
    lo, hi = float(np.min(y_band)), float(np.max(y_band))
    if lo == hi:
        epsilon = abs_zero if lo == 0 else abs(lo) * rel
    else:
        epsilon = (hi - lo) * rel
    from scipy.ndimage import maximum_filter1d, minimum_filter1d  # SciPy's import is slow: only when comparing

    y_min = minimum_filter1d(y_band, size=dx) - epsilon
    y_max = maximum_filter1d(y_band, size=dx) + epsilon

    judged = (t_res >= t_ref[0]) & (t_res <= t_ref[-1])
    t, y = t_res[judged], y_res[judged]
    excess = np.maximum(np.interp(t, t_band, y_min) - y, y - np.interp(t, t_band, y_max))
    excess = np.where(np.isfinite(y), excess, np.inf)
    outside = excess > 0
    n, n_out = int(len(t)), int(np.count_nonzero(outside))
    return BandCheck(
        passed=n > 0 and n_out <= (1.0 - required) * n + 1e-9,
        fraction_inside=(n - n_out) / n if n else 0.0,
        n_samples=n,
        n_outside=n_out,
        max_deviation=float(np.max(excess[outside])) if n_out else 0.0,
        epsilon=epsilon,
        t_band=t_band,
        y_min=y_min,
        y_max=y_max,
    )


def read_signals(path: Path) -> dict[str, np.ndarray]:
    """Read a cross-check CSV into ``{name: values}``, ``"time"`` first.

    Raises
    ------
    ScenarioError
        File missing or unreadable, no ``time`` first column, a row of the
        wrong length, a value that is not a number, time not finite or decreasing.
    """
    path = Path(path)
    try:
        with path.open(newline="", encoding="utf-8") as f:
            rows = [
                (n, row)
                for n, row in enumerate(csv.reader(f, skipinitialspace=True), start=1)
                if any(cell.strip() for cell in row)
            ]
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise ScenarioError(f"{path}: cannot read: {exc}") from exc
    if not rows or rows[0][1][0].strip() != "time":
        first = rows[0][1][0].strip() if rows else ""
        raise ScenarioError(f"{path}: not a CSV with a 'time' first column (first column is {first!r})")
    names = [cell.strip() for cell in rows[0][1]]
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise ScenarioError(f"{path}:{rows[0][0]}: column {dup!r} appears twice")
    if len(rows) < 2:
        raise ScenarioError(f"{path}: no data rows after the header")
    data = np.empty((len(rows) - 1, len(names)))
    for k, (line, row) in enumerate(rows[1:]):
        if len(row) != len(names):
            raise ScenarioError(f"{path}:{line}: expected {len(names)} values, got {len(row)}")
        for j, cell in enumerate(row):
            try:
                data[k, j] = float(cell)
            except ValueError:
                raise ScenarioError(f"{path}:{line}: column {names[j]!r}: not a number: {cell!r}") from None
    time = data[:, 0]
    if not np.all(np.isfinite(time)):
        line = rows[1 + int(np.argmin(np.isfinite(time)))][0]
        raise ScenarioError(f"{path}:{line}: time is not finite")
    back = np.flatnonzero(np.diff(time) < 0)
    if len(back):
        k = int(back[0]) + 1
        raise ScenarioError(
            f"{path}:{rows[1 + k][0]}: time {time[k]:g} s is before the previous "
            f"{time[k - 1]:g} s (time must not decrease)"
        )
    return {name: data[:, j] for j, name in enumerate(names)}


def compare(result_path, reference_path, names=None) -> Comparison:
    """Compare every reference signal (or those in ``names``) with the result.

    Parameters
    ----------
    result_path, reference_path : path-like
        Cross-check CSV files (see the module docstring).
    names : list of str, optional
        Signals to compare; default all reference signals.  Extra result
        signals are ignored; a reference signal missing from the result fails.

    Returns
    -------
    Comparison

    Raises
    ------
    ScenarioError
        A file that cannot be read (see :func:`read_signals`), a name not in
        the reference, a non-finite reference value, or no signal in common.
    """
    result_path, reference_path = Path(result_path), Path(reference_path)
    res, ref = read_signals(result_path), read_signals(reference_path)
    wanted = [n for n in ref if n != "time"] if names is None else list(names)
    unknown = [n for n in wanted if n not in ref or n == "time"]
    if unknown:
        raise ScenarioError(f"{reference_path}: no signal {unknown[0]!r} in the reference")
    if not any(n in res for n in wanted):
        raise ScenarioError(f"{result_path}: none of the signals of {reference_path} is in the result")
    signals = []
    for name in wanted:
        if name not in res:
            signals.append(SignalComparison(name, False, 0.0, 0, math.nan, "missing from the result"))
            continue
        if not np.all(np.isfinite(ref[name])):
            raise ScenarioError(f"{reference_path}: column {name!r}: value is not finite")
        check = band_check(res["time"], res[name], ref["time"], ref[name])
        if check.passed:
            reason = ""
        elif check.n_samples == 0:
            reason = "no result sample within the reference's time span"
        else:
            reason = f"{check.n_outside} of {check.n_samples} samples outside the band"
        signals.append(
            SignalComparison(name, check.passed, check.fraction_inside, check.n_samples, check.max_deviation, reason)
        )
    return Comparison(signals, result_path, reference_path)


def cmd_compare(args: argparse.Namespace) -> int:
    """``astrobaby compare``: print the table; 0 when every signal passes, 1 otherwise."""
    comparison = compare(args.result, args.reference, names=args.names)
    print(comparison.table())
    return 0 if comparison.passed else 1
