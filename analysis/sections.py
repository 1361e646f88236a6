"""The sections of ``analysis.json``, one function each.

A section is ``{"id", "title", "text", "table", "figures"}``: ``text`` one
plain paragraph saying what it shows, ``table`` a mapping name -> value or a
list of rows, ``figures`` paths relative to the run folder.  Every function
here takes what it needs and returns a section; none fails for a run that
lacks what it looks at -- it says so in ``text``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .bangbang import Characterisation  # noqa: E402
from .describing import Loop, MeasuredLaw, gain_balance, predict, relay, simulate_loop  # noqa: E402
from .law import Law  # noqa: E402
from .stagemarks import mark_stages  # noqa: E402
from .stages import Settling, Stages, Window, series_arrays  # noqa: E402
from .traces import (
    Trace,  # noqa: E402
    half_cycles,  # noqa: E402
)

__all__ = [
    "section",
    "AxisResult",
    "stages_section",
    "bangbang_section",
    "describing_section",
    "phase_plane_section",
    "baselines_section",
]


def section(id_: str, title: str, text: str, table, figures=()) -> dict:
    return {"id": id_, "title": title, "text": text, "table": table, "figures": list(figures)}


@dataclass
class AxisResult:
    """What the analysis found on one attitude axis."""

    trace: Trace
    late: np.ndarray  # rows of the late episodes
    stats: Characterisation
    series: list[Window]
    stages: Stages
    law: Law | None
    settling: Settling | None = None  # what stage 3's level changed, when it formed


def _fmt(x, digits=3) -> str:
    return "n/a" if x is None else f"{x:.{digits}g}"


def stages_section(results: list[AxisResult], has_learner: bool, step: float, threshold: float, figures: Path) -> dict:
    if not has_learner:
        return section(
            "stages",
            "The paper's stages",
            "This run has no learner (no schema-learner component), so there are no stages to detect.",
            [],
        )
    rows, figs, parts = [], [], []
    for r in results:
        st = r.stages
        found = "first feature found" + (" on its angle" if st.channel is not None else "")
        for stage, at, how in (
            ("1 null-angle goal", st.null_angle, f"{found}: {st.null_angle_feature}"),
            (
                "2 bang-bang",
                st.bang_bang,
                "first window with >= 90 % of the attitude level's non-zero commands at the bound",
            ),
            (
                "3 oscillation-free level",
                st.level_formed,
                f"a 'bang-bang goal passed' event: {st.level_goal}"
                if st.level_goal
                else "a 'bang-bang goal passed' event (stage 3's level formed)",
            ),
            (
                "3 chatter",
                st.oscillation_free,
                f"by {st.oscillation_free_by}"
                if st.oscillation_free_by
                else f"chatter amplitude < {threshold:g} rad, or a delta feature",
            ),
            *_settled(r.settling),
        ):
            rows.append(
                {
                    "axis": r.trace.axis.name,
                    "stage": stage,
                    "step": at,
                    "time (s)": None if at is None else at * step,
                    "criterion": how,
                }
            )
        parts.append(
            f"{r.trace.axis.name}: stage 1 at step {st.null_angle}, stage 2 at {st.bang_bang}, "
            f"stage 3 at {st.level_formed} (its level), chatter below the threshold at {st.oscillation_free}"
        )
        name = f"stages_{r.trace.axis.name}.png"
        _plot_series(r, threshold, figures / name)
        figs.append(f"figures/{name}")
    text = (
        "The step at which each of the paper's three stages first appears on each axis: the learner nulls "
        "its angle (the first generalization that found a feature on the angle's percept channel, from the "
        "knowledge base's events), its attitude commands become "
        "bang-bang, and the angle error stops oscillating; None means not reached. " + "; ".join(parts) + "."
    )
    return section("stages", "The paper's stages", text, rows, figs)


def _settled(s: Settling | None) -> list[tuple]:
    """The stages table's row of what stage 3's level changed (none when it did not form)."""
    if s is None:
        return []
    return [
        (
            "3 its level's effect",
            s.step,
            f"over the {s.episodes} episodes before it and as many after: chatter amplitude "
            f"{_fmt(s.chatter_before)} -> {_fmt(s.chatter_after)} rad, overshoot {_fmt(s.overshoot_before)} -> "
            f"{_fmt(s.overshoot_after)} rad (the peak error between the first and second zero crossings)",
        )
    ]


def _plot_series(r: AxisResult, threshold: float, path: Path) -> None:
    s = series_arrays(r.series)
    fig, (a, b) = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    a.plot(s["start"], s["saturated"], "o-", ms=3)
    a.axhline(0.9, color="0.5", ls=":")
    a.set_ylabel("saturated fraction")
    b.semilogy(s["start"], s["amplitude"], "o-", ms=3, color="tab:orange")
    b.axhline(threshold, color="0.5", ls=":")
    b.set_ylabel("chatter amplitude (rad)")
    b.set_xlabel("step (window start)")
    for ax in (a, b):
        mark_stages(ax, r.stages)  # coinciding stages: interleaved dashes
    if a.get_legend_handles_labels()[0]:  # no stage reached yet: nothing to label
        a.legend(fontsize=7)
    a.set_title(f"{r.trace.axis.name}: attitude commands and chatter per window")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def bangbang_section(results: list[AxisResult], note: str, figures: Path) -> dict:
    rows, figs, parts = [], [], []
    for r in results:
        rows.append({"axis": r.trace.axis.name, **r.stats.table()})
        parts.append(
            f"{r.trace.axis.name}: {_fmt(r.stats.saturated)} of the attitude commands saturated, "
            f"{_fmt(r.stats.switching_rate)} switches per second, chatter of "
            f"{_fmt(r.stats.amplitude)} rad at {_fmt(r.stats.omega)} rad/s"
            + ("" if r.stats.random_share is None else f", {_fmt(r.stats.random_share)} of its commands random")
            + ("" if r.stats.stage3_share is None else f", {_fmt(r.stats.stage3_share)} stage 3's level's")
        )
        name = f"chatter_{r.trace.axis.name}.png"
        _plot_chatter(r, figures / name)
        figs.append(f"figures/{name}")
    text = (
        "How bang-bang the attitude control is in the late episodes: the share of non-zero attitude "
        "commands at the bound, how often the command changes sign, the amplitude (median "
        "half-cycle peak) and frequency of the angle error's oscillation, and the share of the channel's "
        "commands that were the bootstrap's random signal (and, where stage 3 formed, its level's, which are not "
        "counted among the attitude commands). " + "; ".join(parts) + ". " + note
    )
    return section("bangbang", "Bang-bang characterisation", text, rows, figs)


def _plot_chatter(r: AxisResult, path: Path, episodes: int = 3) -> None:
    tr = r.trace
    late = np.unique(tr.episode[r.late])
    late = late[late >= 0][-episodes:]
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 4.5), sharex=True)
    for k in late:
        m = tr.episode == k
        t = tr.time[m] - tr.time[m][0]
        a.plot(t, tr.e[m], label=f"episode {k}")
        b.step(t, tr.u[m], where="post")
    a.axhline(0, color="0.7", lw=0.5)
    a.set_ylabel("angle error (rad)")
    a.legend(fontsize=7)
    b.set_ylabel("command")
    b.set_xlabel("time in episode (s)")
    a.set_title(f"{tr.axis.name}: the last episodes")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _simulated(loop: Loop, F, r: AxisResult, step: float, delay_steps: int, periods: int = 5):
    """The linearised loop simulated from rest at the measured amplitude: the half-cycle peak after ``periods``."""
    if not (r.stats.amplitude and r.stats.omega):
        return None
    t, e = simulate_loop(
        loop.alpha, loop.lead, delay_steps, F, step, periods * 2 * np.pi / r.stats.omega, r.stats.amplitude
    )
    peaks, _, _ = half_cycles(np.r_[0.0, e], np.zeros(len(e) + 1, dtype=int), step)
    return float(peaks[-1]) if peaks.size else None


def describing_section(
    results: list[AxisResult], loops: dict[str, Loop], note: str, figures: Path, step: float, delay_steps: int
) -> dict:
    rows, figs, parts = [], [], []
    for r in results:
        law, loop = r.law, loops[r.trace.axis.name]
        if law is None:
            parts.append(f"{r.trace.axis.name}: too few saturated attitude commands to fit the law")
            continue
        amplitudes = np.logspace(-3, 1, 120)
        cases = (
            ("learned command map", MeasuredLaw(law.map_x, law.map_y)),
            (f"relay +-{law.bound:.2g}, hysteresis {law.hysteresis:.2g} rad", relay(law.bound, law.hysteresis)),
        )
        responses = []
        for label, F in cases:
            p = predict(loop, F, amplitudes)
            balance = gain_balance(loop, F, r.stats.amplitude) if r.stats.amplitude else None
            simulated = _simulated(loop, F, r, step, delay_steps)
            responses.append((label, p))
            rows.append(
                {
                    "axis": r.trace.axis.name,
                    "nonlinearity": label,
                    "lead T (s)": loop.lead,
                    "delay (s)": loop.delay,
                    "alpha_max (rad/s^2)": loop.alpha,
                    "predicted amplitude (rad)": p.amplitude,
                    "predicted frequency (rad/s)": p.omega,
                    "measured amplitude (rad)": r.stats.amplitude,
                    "measured frequency (rad/s)": r.stats.omega,
                    "frequency balancing the gain at the measured amplitude (rad/s)": balance,
                    "linearised loop from the measured amplitude: amplitude after 5 periods (rad)": simulated,
                }
            )
            parts.append(
                f"{r.trace.axis.name}, {label}: "
                + (
                    f"limit cycle of {_fmt(p.amplitude)} rad at {_fmt(p.omega)} rad/s"
                    if p.omega is not None
                    else f"no limit cycle (the loop lags more than 180 deg), gain balance at the measured amplitude "
                    f"{_fmt(balance)} rad/s"
                )
                + f" vs measured {_fmt(r.stats.amplitude)} rad at {_fmt(r.stats.omega)} rad/s"
                f" (the linearised loop, simulated from that amplitude, is at {_fmt(simulated)} rad after 5 periods)"
            )
        name = f"describing_function_{r.trace.axis.name}.png"
        _plot_nyquist(loop, cases, responses, figures / name, r.trace.axis.name, r.stats.omega)
        figs.append(f"figures/{name}")
    text = (
        "The describing-function prediction of the attitude chatter (python-control): the learned law, "
        "reduced to a function of sigma = e + T de/dt, acting on the axis linearised from the plant "
        "(alpha_max / s^2) with the control step's delay, against the measured amplitude and frequency; and that loop "
        "simulated at the control step (python-control) from the measured amplitude. " + "; ".join(parts) + ". " + note
    )
    return section("describing_function", "Describing-function prediction of the chatter", text, rows, figs)


def _plot_nyquist(loop: Loop, cases, responses, path: Path, axis: str, measured: float | None) -> None:
    from .describing import linear_part

    H = linear_part(loop)
    w = np.logspace(np.log10(loop.omega_max) - 3, np.log10(loop.omega_max), 800)
    Hj = np.array([complex(H(1j * x)) for x in w])
    fig, ax = plt.subplots(figsize=(7, 5.5))
    ax.plot(Hj.real, Hj.imag, "k-", label="H(jω), linearised axis with delay")
    for (label, _), (_, p) in zip(cases, responses):
        N = p.response.N_vals  # python-control keeps -1/N(A) there
        ax.plot(N.real, N.imag, "-", lw=1.5, label=f"-1/N(A): {label}")
        for a, om in p.intersections[:1]:
            z = complex(H(1j * om))
            ax.plot(z.real, z.imag, "o", mfc="none", ms=9, color="r", label=f"predicted: A={a:.3g}, ω={om:.3g}")
    if measured is not None:
        z = complex(H(1j * measured))
        ax.plot(z.real, z.imag, "*", ms=12, color="tab:green", label=f"H at the measured ω = {measured:.3g} rad/s")
    lim = 3 * abs(complex(H(1j * (measured or loop.omega_max / 10))))
    ax.set_xlim(-lim, 0.3 * lim)
    ax.set_ylim(-0.6 * lim, 0.6 * lim)
    ax.axhline(0, color="0.8", lw=0.5)
    ax.axvline(0, color="0.8", lw=0.5)
    ax.set_xlabel("real")
    ax.set_ylabel("imaginary")
    ax.set_title(f"{axis}: Nyquist curve and describing functions")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def phase_plane_section(results: list[AxisResult], figures: Path, note: str) -> dict:
    from .phaseplane import plot_phase_plane

    rows, figs = [], []
    for r in results:
        name = f"phase_plane_{r.trace.axis.name}.png"
        counts = plot_phase_plane(
            r.trace, r.late, r.law, figures / name, f"{r.trace.axis.name}: phase plane of the late episodes"
        )
        law = r.law
        rows.append(
            {
                "axis": r.trace.axis.name,
                **counts,
                "fitted lead T (s)": None if law is None else law.lead,
                "sign agreement of the line": None if law is None else law.agreement,
                "hysteresis (rad)": None if law is None else law.hysteresis,
            }
        )
        figs.append(f"figures/{name}")
    text = (
        "The angle error against its rate in the late episodes, coloured by the sign of the command "
        "that followed; the triangles are the learned switching points (where the command changes "
        "sign), the dashed line the switching line e + T de/dt = 0 fitted to the saturated commands, "
        "and the green curve the time-optimal switching curve e = -ω|ω|/(2 alpha_max). " + note
    )
    return section("phase_plane", "Phase plane", text, rows, figs)


def _episode_stats(steps, reached, t_opt) -> dict:
    steps, reached, t_opt = (np.asarray(x, dtype=float) for x in (steps, reached, t_opt))
    ok = reached > 0
    return {
        "episodes": int(steps.size),
        "reached": int(np.count_nonzero(ok)),
        "mean steps to goal (reached)": float(np.mean(steps[ok])) if ok.any() else None,
        "mean steps / t_optimal (reached)": float(np.mean(steps[ok] / t_opt[ok])) if ok.any() else None,
        "mean t_optimal (steps)": float(np.mean(t_opt)) if t_opt.size else None,
    }


def baselines_section(
    learner_episodes: dict | None, baselines: dict, late_first: int, figures: Path, reason: str | None
) -> dict:
    title = "Baselines: time to goal"
    if reason is not None:
        return section("baselines", title, f"No baseline comparison: {reason}.", [])
    counts = [len(b["episodes"]["steps"]) for b in baselines.values()]
    if learner_episodes is not None:
        counts.append(len(learner_episodes["steps"]))
    n = min(counts)  # the episodes every controller finished, from the same starts
    rows = []
    if learner_episodes is not None and "t_optimal" in learner_episodes:
        le = learner_episodes
        rows.append(
            {
                "controller": "learner, the same episodes",
                **_episode_stats(le["steps"][:n], le["reached"][:n], le["t_optimal"][:n]),
            }
        )
        rows.append(
            {
                "controller": "learner, late episodes",
                **_episode_stats(le["steps"][late_first:], le["reached"][late_first:], le["t_optimal"][late_first:]),
            }
        )
    for law, b in baselines.items():
        e = b["episodes"]
        rows.append(
            {"controller": f"{law} baseline", **_episode_stats(e["steps"][:n], e["reached"][:n], e["t_optimal"][:n])}
        )
    _plot_baselines(learner_episodes, baselines, n, figures / "baselines.png")
    text = (
        f"Steps to reach the beacon in the first {n} episodes, which start from the same poses and beacons "
        "for every controller (same scenario and seed, the learner swapped for a baseline built with "
        "python-control from the linearised plant: the time-optimal bang-bang law and a discrete LQR), "
        "next to t_optimal, the rest-to-rest turn-then-thrust bound (the baselines do not brake, so they "
        "can beat it); the learner's late episodes, which start elsewhere, are given in steps / t_optimal."
    )
    return section("baselines", title, text, rows, ["figures/baselines.png"])


def _plot_baselines(learner: dict | None, baselines: dict, n: int, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(9, 4.5))
    k = np.arange(n)
    first = next(iter(baselines.values()))["episodes"]
    ax.plot(k, first["t_optimal"][:n], "k_", ms=14, mew=2, label="t_optimal")
    series = ([("learner", learner)] if learner is not None else []) + [
        (f"{law} baseline", b["episodes"]) for law, b in baselines.items()
    ]
    for i, (label, e) in enumerate(series):
        steps, reached = np.asarray(e["steps"][:n]), np.asarray(e["reached"][:n]) > 0
        x = k + (i - len(series) / 2) * 0.15
        (line,) = ax.plot(x[reached], steps[reached], "o", ms=5, label=f"{label} (reached)")
        if not reached.all():
            ax.plot(x[~reached], steps[~reached], "x", ms=6, color=line.get_color(), label=f"{label} (not reached)")
    ax.set_xlabel("episode (same start for every controller)")
    ax.set_ylabel("steps")
    ax.set_title("Time to goal")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
