"""Saving a learner into its knowledge base (records out) and restoring it (records in).

Sec. II-B(1): the knowledge is stored in a semantic network
(:mod:`~astrobaby.controller.knowledge`): :func:`snapshot` writes what :class:`Knowledge` holds,
:func:`restore` reads it back, every record checked (:mod:`~astrobaby.controller.records`).  Which
file a learner opens, and the copy of an earlier run's: :mod:`~astrobaby.controller.kbfiles`.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from astrobaby.cosim.errors import ParameterError

from .experience import Trials
from .generalization import Feature
from .interface import command_levels
from .knowledge import KnowledgeBase
from .levels import Goal, Level, Plan
from .records import Damaged, Record, check_meta, pack_grid, pack_trial
from .schema import Schema, Statistics

__all__ = ["Knowledge", "snapshot", "restore", "feature_text", "parse_feature"]


def feature_text(features) -> str:
    """``["channel:1", "product:0,2"]`` as JSON."""
    return json.dumps([f"{f.kind}:{','.join(map(str, f.channels))}" for f in features])


def parse_feature(text: str) -> tuple[Feature, ...]:
    out = []
    for item in json.loads(text):
        kind, chans = item.split(":")
        out.append(Feature(kind, tuple(int(c) for c in chans.split(","))))
    return tuple(out)


def _vec(a) -> str:
    return _numbers(np.asarray(a, dtype=float).ravel().tolist())


def _numbers(values: list) -> str:
    """A (nested) list of finite numbers as JSON: ``str`` writes the same text as ``json.dumps``
    (``repr`` of each float), several times faster -- a snapshot writes thousands of these."""
    text = str(values)
    return json.dumps(values) if "n" in text else text  # inf, nan: JSON's own spelling


def _passed_by(chain, pos: int):
    """The level that passed ``chain[pos]`` its goal ("make f = c"): the nearest coarser level whose
    plan holds every feature of that goal (with ``decomposition.mode`` ``string`` or ``parallel``
    each sub-goal of a plan has a level of its own, all of them linked to the plan's level); None
    for the creator's goal."""
    if chain[pos].within is not None:  # stage 3: passed by its bang-bang level
        return next(lv for lv in chain if lv.id == chain[pos].within)
    wanted = {f.name for f in chain[pos].goal.features}
    if not wanted:
        return None
    for lv in reversed(chain[:pos]):
        if lv.plan is not None and wanted <= {f.name for f in lv.plan.features}:
            return lv
    return chain[pos - 1] if pos else None


@dataclass
class Knowledge:
    """What a knowledge base keeps of a learner, as records: the chain of levels (with their plans,
    schemata and experience statistics), the numbering of levels and schemata, the quanta, the step,
    and the state of the bootstrap's random generator (None: not kept)."""

    levels: list[Level]
    next_level: int
    counts: dict[str, int]  # next_id, created, killed (:meth:`Abduction.counts`)
    quanta: np.ndarray | None
    change_quanta: np.ndarray | None
    step: int
    rng: dict | None = None
    #: the recent steps a new level replays (:class:`~astrobaby.controller.experience.Trials`), while such a
    #: level can still be made (:attr:`~astrobaby.controller.chain.Chain.keeping`); restored: their
    #: ``(number, trial)`` rows
    trials: Trials | list | None = None
    #: the creator's goal is judged ahead, the learner's choice (:meth:`~astrobaby.controller.chain.Chain.watch`)
    goal_ahead: bool = False
    #: the record of the plan's judgement (:meth:`~astrobaby.controller.verdict.Verdict.records`; None: none kept)
    verdict: dict | None = None


def snapshot(kb: KnowledgeBase | None, knowledge: Knowledge, params, run_state: dict | None = None) -> None:
    """Write the semantic network and commit (once per episode, and at the end).

    Levels and links are rewritten; a level's schemata and statistics only where they changed since
    the last snapshot -- all of them for a level made since (and everything at a learner's first
    snapshot); the rows of the levels that went are deleted; nothing when the knowledge is saved at
    its step already (the master kept its record with it just before an episode's reset), or without
    a knowledge base (None: frozen, or no run folder).  ``run_state``: the master's record of the run
    at this moment (opaque here), kept in the same commit.
    """
    if kb is None or run_state is None and kb.step_saved == knowledge.step:
        return
    chain = knowledge.levels
    shape = tuple((lv.id, lv.created) for lv in chain)  # a level made anew changes it
    saved = kb.chain_saved
    whole = saved is None  # this learner's first: what the file holds may be another's
    fresh = {i for i, _ in shape} if whole else {i for i, c in shape if (i, c) not in saved}
    if whole:
        kb.forget_levels(None)
    elif saved != shape:  # the levels made anew lose their old rows, those gone all of theirs
        kb.forget_levels(sorted(fresh | ({i for i, _ in saved} - {i for i, _ in shape})))
        kb.mark_active(chain[-1].id)
    levels, links, schemata = [], [], []
    for pos, lv in enumerate(chain):
        plan = lv.plan
        g = lv.goal
        levels.append(
            (
                lv.id,
                pos,
                lv.created,
                g.describe(),
                feature_text(g.features),
                json.dumps(g.target if g.features else [g.target]),
                json.dumps(list(g.band)),
                plan.describe() if plan else None,
                feature_text(plan.features) if plan else None,
                _vec(plan.c) if plan else None,
                _vec(plan.band) if plan else None,
                _vec(plan.action) if plan else None,
                plan.n if plan else None,
                json.dumps(list(lv.channels)) if lv.channels is not None else None,
            )
        )
        coarse = _passed_by(chain, pos)
        if coarse is not None:
            links.append((coarse.id, lv.id, g.describe()))
        every = lv.id in fresh
        for s in lv.schemata if every else lv.changed:
            if s.saved and not every:
                continue
            s.saved = True
            schemata.append(
                (
                    s.id,
                    lv.id,
                    _numbers(list(s.key)),
                    _vec(s.action),
                    pack_grid(s.percept),
                    pack_grid(s.context),
                    s.stats.n,
                    s.stats.mean,
                    s.stats.successes,
                    int(s.promoted),
                    int(s.killed),
                    s.created,
                    int(lv is chain[-1]),
                )
            )
        lv.changed.clear()
    kb.save_levels(levels, links)
    kb.save_typical([row for lv in chain for row in _typical_rows(lv, lv.id in fresh)])
    kb.save_explored(
        [
            (lv.id, row, _numbers(list(cell)), pack_grid(n), pack_grid(total), count, pack_grid(sq))
            for lv in chain
            for row, cell, n, total, sq, count in lv.typical.explored_rows(everything=lv.id in fresh)
        ]
    )
    _save_trials(kb, knowledge.trials, whole)
    kb.chain_saved = shape
    kb.save_schemata(schemata)
    k = knowledge
    kb.set_meta(
        percept_size=params.percept_size,
        action_size=params.action_size,
        quanta=None if k.quanta is None else [float(q) for q in k.quanta],
        change_quanta=None if k.change_quanta is None else [float(q) for q in k.change_quanta],
        step=k.step,
        killed=k.counts["killed"],
        next_id=k.counts["next_id"],
        next_level=k.next_level,
        scales={str(lv.id): lv.scale for lv in chain},
        seen={str(lv.id): lv.seen for lv in chain},
        fine={str(lv.id): lv.fine for lv in chain},
        commands={str(lv.id): None if lv.commands is None else [bool(c) for c in lv.commands] for lv in chain},
        quiet_sq={str(lv.id): lv.typical.quiet_squares() for lv in chain},
        excluded={str(lv.id): [bool(c) for c in lv.excluded] for lv in chain if lv.excluded is not None},
        progress={
            str(lv.id): {
                "record": list(lv.record),
                "steps": lv.episode_steps,
                "met": lv.episode_met,
                "shares": lv.shares,
            }
            for lv in chain
            if lv.record or lv.episode_steps
        },
        within={str(lv.id): lv.within for lv in chain if lv.within is not None},
        bangbang={str(lv.id): list(lv.bangbang) for lv in chain if any(lv.bangbang)},
        signal_rng=k.rng,
        goal_ahead=k.goal_ahead,
        verdict=k.verdict,
    )
    if run_state is not None:
        kb.set_meta(run_state=run_state)
    kb.commit()
    kb.step_saved = knowledge.step


def _typical_rows(level, whole: bool) -> list[tuple[int, str, bytes, bytes]]:
    """The rows of ``level``'s typical statistics (its finest cells changed since the last snapshot, all
    of them when ``whole``): each cell's ``n`` and ``total`` packed (:func:`pack_grid`) as slices of its
    level's block, packed at once."""
    keys, n, total = level.typical.rows(everything=whole)
    if not keys:
        return []
    size, n, total = n[0].nbytes, pack_grid(n), pack_grid(total)
    return [
        (level.id, _numbers(list(key)), n[i : i + size], total[i : i + size])
        for key, i in zip(keys, range(0, len(n), size))
    ]


def _save_trials(kb: KnowledgeBase, trials: Trials | None, whole: bool) -> None:
    """The trials that came since the last snapshot (all of them when ``whole``, or when they started
    over: a plan dropped, :meth:`~astrobaby.controller.chain.Chain.drop_plan`); none once no level that
    replays them can be made any more (``trials`` None)."""
    if trials is None:
        if kb.trials_saved:
            kb.save_trials([], None)
            kb.trials_saved = 0
        return
    whole = whole or trials is not kb.trials_of
    kb.trials_of = trials
    rows = [(seq, None if t is None else pack_trial(t)) for seq, t in trials.since(0 if whole else kb.trials_saved)]
    kb.save_trials(rows, None if whole else trials.made - len(trials.items) + 1)  # whole: none else kept
    kb.trials_saved = trials.made


def restore(kb: KnowledgeBase, p, grid: np.ndarray, make_level: Callable[..., Level]) -> Knowledge | None:
    """The network saved by :func:`snapshot` (None when it holds no level yet), for a learner with
    parameters ``p``, command grid ``grid`` and levels made by ``make_level`` (:meth:`Chain.level`)."""
    meta = kb.meta()
    if kb.lacks_squares():
        raise ParameterError(
            f"knowledge base {kb.path}: version {meta.get('version')} keeps no squares of the random signal's "
            f"Δgoodness, which the attention's relevance reads since version 4: it can be shown and "
            "reported, not resumed or run frozen (start the run afresh)",
            ("knowledge_base",),
        )
    if meta.get("percept_size") not in (None, p.percept_size) or meta.get("action_size") not in (None, p.action_size):
        raise ParameterError(
            f"knowledge base {kb.path}: made for {meta.get('percept_size')} percept and "
            f"{meta.get('action_size')} action channels, this learner has "
            f"{p.percept_size} and {p.action_size}",
            ("knowledge_base",),
        )
    kb.step_saved = meta.get("step")
    rows = kb.rows("levels", "position")
    if not rows:
        return None
    check_meta(meta, p.percept_size, p.action_size, grid.shape[1])
    scales = meta.get("scales") or {}
    ahead = bool(meta.get("goal_ahead", False))
    h = p.decomposition.goal_anticipation
    if h is None:  # the learner's choice, as it made it
        h = p.decomposition.anticipation if ahead else 0.0
    chain = []
    for row in rows:
        r = Record("levels", row)
        plan = None
        if row["plan_features"] is not None:
            features = r.features("plan_features", p.percept_size)
            plan = Plan(
                features,
                r.floats("plan_c", len(features)),
                r.floats("plan_band", len(features)),
                r.floats("plan_action", p.action_size),
                r.count("plan_n"),
            )
        features = r.features("goal_features", p.percept_size)
        target = r.floats("goal_target", len(features) or 1).tolist()
        goal = (
            Goal(
                features,
                tuple(target),
                tuple(r.floats("goal_band", len(features)).tolist()),
                p.decomposition.anticipation,
            )
            if features
            else Goal((), target[0], anticipation=h)
        )
        lv = Level(r.count("id"), goal, r.count("created"), plan=plan)
        lv.scale = float(scales.get(str(lv.id), 0.0))
        lv.seen = int((meta.get("seen") or {}).get(str(lv.id), 0))
        lv.channels = r.ints("channels") if row["channels"] is not None else None
        lv.fine = float((meta.get("fine") or {}).get(str(lv.id), 1.0))
        commands = (meta.get("commands") or {}).get(str(lv.id))
        lv.commands = None if commands is None else np.array(commands, dtype=bool)
        excluded = (meta.get("excluded") or {}).get(str(lv.id))
        lv.excluded = None if excluded is None else np.array(excluded, dtype=bool)
        progress = (meta.get("progress") or {}).get(str(lv.id)) or {}
        lv.record = [float(v) for v in progress.get("record", [])]
        lv.episode_steps, lv.episode_met = int(progress.get("steps", 0)), int(progress.get("met", 0))
        shares = progress.get("shares")
        lv.shares = None if shares is None else [float(v) for v in shares]
        within = (meta.get("within") or {}).get(str(lv.id))
        lv.within = None if within is None else int(within)
        lv.bangbang = [int(v) for v in (meta.get("bangbang") or {}).get(str(lv.id), [0, 0])]
        made = make_level(lv.id, lv.goal, lv.created, lv.channels, lv.fine)
        lv.typical = made.typical
        sq = (meta.get("quiet_sq") or {}).get(str(lv.id))
        if sq is not None:
            lv.typical.load_quiet_squares(sq)
        if plan is None:
            lv.index = made.index
        chain.append(lv)
    by_id = {lv.id: lv for lv in chain}
    for lv in chain:
        if lv.within is not None:
            if lv.within not in by_id or by_id[lv.within].within is not None:
                raise Damaged(
                    f"meta within is {meta['within']}: level {lv.id} in the band of level {lv.within}, which is "
                    "not a level of stages 1 and 2"
                )
            by_id[lv.within].hold = lv
    counted = set()
    levels = grid.shape[1]
    for row in kb.rows("typical", "level, key"):  # the experience statistics, exactly
        lv = by_id.get(row["level"])
        if lv is not None:
            r = Record("typical", row)
            lv.typical.load(r.ints("key"), r.grid("n", p.action_size, levels), r.grid("total", p.action_size, levels))
            counted.add(lv.id)
    for row in kb.rows("explored", "level, row") if kb.has("explored") else []:  # in the order met
        lv = by_id.get(row["level"])
        if lv is not None:
            r = Record("explored", row)
            n, total, sq = (r.grid(c, p.action_size, levels) for c in ("n", "total", "sq"))
            lv.typical.load_explored(r.count("row"), r.ints("cell"), n, total, sq, r.count("count"))
    records = [Record("trials", row) for row in (kb.rows("trials", "seq") if kb.has("trials") else [])]
    trials = [(r.count("seq"), r.trial("trial", p.percept_size, p.action_size)) for r in records]
    kb.trials_saved = trials[-1][0] if trials else 0
    for row in kb.rows("schemata"):
        lv = by_id.get(row["level"])
        if lv is None:
            continue
        r = Record("schemata", row)
        s = Schema(
            r.count("id"),
            lv.id,
            r.ints("key"),
            r.floats("action", p.action_size),
            r.floats("percept", p.percept_size),
            r.floats("context", p.percept_size),
            r.count("created"),
            Statistics(r.count("n"), r.number("mean"), r.count("successes")),
            r.flag("promoted"),
            r.flag("killed"),
            desired=p.abduction.desired,
        )
        lv.schemata.append(s)
        if lv.index is not None:
            lv.index.add(s)
        if s.killed:  # its rule stays out of the decision
            lv.typical.bar(s.key, command_levels(grid, s.action))
        if lv.id not in counted:  # no experience statistics saved: rebuilt from the schemata's
            lv.typical.add(s.key, command_levels(grid, s.action), s.stats.mean, s.stats.n)
    counts = {
        "next_id": int(meta.get("next_id", 1)),
        "created": sum(len(lv.schemata) for lv in chain),
        "killed": int(meta.get("killed", 0)),
    }
    quanta, change = meta.get("quanta"), meta.get("change_quanta")
    return Knowledge(
        chain,
        int(meta.get("next_level", max(lv.id for lv in chain) + 1)),
        counts,
        None if quanta is None else np.array(quanta),
        None if change is None else np.array(change),
        int(meta.get("step", 0)),
        meta.get("signal_rng") if p.resume is not None and not p.frozen else None,  # a stream goes on when resumed
        trials,
        ahead,
        meta.get("verdict"),
    )
