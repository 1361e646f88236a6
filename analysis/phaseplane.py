"""The phase plane of an attitude axis: angle error vs its rate.

Drawn: the states of the late episodes (coloured by the sign of the command
that answered them), the learned switching points (where the command changes
sign), the switching line fitted to them (``e + T de/dt = 0``), and the
time-optimal switching curve of the double integrator,
``e = -de/dt |de/dt| / (2 alpha_max)``.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .law import Law, switching_points  # noqa: E402
from .traces import Trace  # noqa: E402

__all__ = ["switching_curve", "plot_phase_plane"]


def switching_curve(rate: np.ndarray, alpha_max: float) -> np.ndarray:
    """The time-optimal switching curve: the angle error ``-rate |rate| / (2 alpha_max)``."""
    return -rate * np.abs(rate) / (2 * alpha_max)


def _legend(fig, ax) -> None:
    """The legend under the axes, off the data (the states fill the plane); the states' dots enlarged
    to a legible size and made opaque, the switching points' triangles at their plotted size."""
    legend = fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncols=3, fontsize=7)
    for handle in legend.legend_handles:
        if handle.get_marker() == ".":
            handle.set_markersize(_LEGEND_DOT)
            handle.set_alpha(1.0)


#: marker size of the states' dots in the legend (points; they are plotted at 1.5)
_LEGEND_DOT = 4.0


def plot_phase_plane(trace: Trace, rows: np.ndarray, law: Law | None, path: Path, title: str) -> dict:
    """Draw the phase plane of ``trace`` over ``rows`` into ``path``; returns counts for the table."""
    ok = rows & np.isfinite(trace.rate) & np.isfinite(trace.u)
    fig, ax = plt.subplots(figsize=(7, 6.3), layout="constrained")
    for sign, colour, label in (
        (1, "tab:red", "command > 0"),
        (-1, "tab:blue", "command < 0"),
        (0, "0.6", "command 0"),
    ):
        sel = ok & (np.sign(np.round(trace.u, 9)) == sign)
        ax.plot(trace.e[sel], trace.rate[sel], ".", ms=1.5, color=colour, alpha=0.35, label=label)
    at, sign, rate = switching_points(trace, ok)
    for s, marker, label in ((1, "^", "switch to +"), (-1, "v", "switch to -")):
        m = sign == s
        ax.plot(trace.e[at][m], rate[m], marker, ms=5, mfc="none", color="k", label=label)
    finite = trace.rate[ok]
    wmax = float(np.nanmax(np.abs(finite))) if finite.size else 1.0
    w = np.linspace(-wmax, wmax, 200)
    ax.plot(
        switching_curve(w, trace.axis.alpha_max),
        w,
        "g-",
        lw=2,
        label=f"time-optimal curve (alpha_max = {trace.axis.alpha_max:.3g} rad/s²)",
    )
    if law is not None:
        ax.plot(-law.lead * w, w, "m--", lw=1.5, label=f"fitted switching line, T = {law.lead:.2f} s")
    emax = float(np.nanmax(np.abs(trace.e[ok]))) if ok.any() else np.pi
    ax.set_xlim(-1.05 * emax, 1.05 * emax)
    ax.set_ylim(-1.05 * wmax, 1.05 * wmax)
    ax.axhline(0, color="0.8", lw=0.5)
    ax.axvline(0, color="0.8", lw=0.5)
    ax.set_xlabel(f"{trace.axis.name} angle error e (rad)")
    ax.set_ylabel("rate de/dt (rad/s)")
    ax.set_title(title)
    _legend(fig, ax)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return {"states": int(np.count_nonzero(ok)), "switching points": int(at.size)}
