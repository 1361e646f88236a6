"""The learned attitude law, measured: switching points, switching line, command map.

From the rows of a :class:`~astrobaby.analysis.traces.Trace` (late episodes):

* switching points: the states (e, de/dt) at which the attitude command
  changes sign (between consecutive non-zero commands of an episode);
* the switching line ``sigma = e + T de/dt``: the lead ``T`` (s) whose sign
  agrees best with the sign of the attitude level's saturated commands (a
  grid search over ``T >= 0``; the smallest best ``T``);
* the hysteresis: the median of ``sigma * new sign`` at the switching points
  (> 0: the law switches late, like a relay with hysteresis; clipped at 0);
* the command map: the mean command (of whichever level acted) in bins of
  sigma -- the learned law's own nonlinearity, for the describing function.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .bangbang import attitude_commands
from .traces import Trace

__all__ = ["Law", "fit_law", "switching_points"]


@dataclass(frozen=True)
class Law:
    lead: float  # s
    agreement: float  # fraction of saturated commands whose sign sigma gives
    hysteresis: float  # rad (of sigma)
    bound: float  # mean |command| of the saturated attitude commands
    map_x: np.ndarray  # sigma bin centres, rad
    map_y: np.ndarray  # mean command in each bin
    switches: int


def switching_points(trace: Trace, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rows (indices) where the non-zero command changes sign within an episode, and the new signs."""
    idx = np.flatnonzero(rows & np.isfinite(trace.u) & (np.abs(trace.u) > 1e-9))
    if idx.size < 2:
        return np.array([], dtype=int), np.array([]), np.array([])
    s = np.sign(trace.u[idx])
    change = (s[1:] != s[:-1]) & (trace.episode[idx[1:]] == trace.episode[idx[:-1]])
    at = idx[1:][change]
    return at, s[1:][change], trace.rate[at]


def fit_law(
    trace: Trace, levels: set[int], rows: np.ndarray, leads: np.ndarray | None = None, bins: int = 41
) -> Law | None:
    """Fit the switching line, the hysteresis and the command map (None: too few commands)."""
    leads = np.linspace(0.0, 5.0, 101) if leads is None else leads
    att = attitude_commands(trace, levels, rows) & np.isfinite(trace.rate)
    sat = att & (np.abs(trace.u) >= trace.axis.bound * (1 - 1e-6))
    if np.count_nonzero(sat) < 10:
        return None
    e, r, s = trace.e[sat], trace.rate[sat], np.sign(trace.u[sat])
    agree = np.array([np.mean(np.sign(e + T * r) == s) for T in leads])
    k = int(np.argmax(agree))
    lead = float(leads[k])
    at, sign, rate = switching_points(trace, rows & np.isfinite(trace.rate))
    sigma_at = trace.e[at] + lead * rate
    hysteresis = max(float(np.median(sigma_at * sign)), 0.0) if at.size else 0.0
    use = rows & np.isfinite(trace.rate) & np.isfinite(trace.u)
    sigma = trace.e[use] + lead * trace.rate[use]
    edges = np.quantile(sigma, np.linspace(0.01, 0.99, bins + 1))
    which = np.digitize(sigma, edges[1:-1])
    xs, ys = [], []
    for b in range(bins):
        inside = which == b
        if np.count_nonzero(inside) >= 5:
            xs.append(float(np.mean(sigma[inside])))
            ys.append(float(np.mean(trace.u[use][inside])))
    return Law(
        lead,
        float(agree[k]),
        hysteresis,
        float(np.mean(np.abs(trace.u[sat]))),
        np.array(xs),
        np.array(ys),
        int(at.size),
    )
