"""``astrobaby export controller --kb DIR/kb.sqlite [--frozen] -o FMU``: the schema learner,
with the knowledge base of a run, as an FMI 2.0 co-simulation FMU (see :mod:`astrobaby.cosim.export`).

The learner's parameters come from the run that wrote the knowledge base
(``DIR/summary.json`` names its scenario and seed; the scenario holds the
``schema-learner`` component), or from ``--scenario``, or -- with neither -- from
the knowledge base itself (its channel counts; every other parameter at its
default); ``--param`` goes on top.  The knowledge base is copied into the FMU's
resources.  ``--frozen``: the FMU acts on what it knows (and, where it knows
nothing, the bootstrap's random signal) and learns nothing; otherwise it goes on
learning, in a copy of the knowledge base in its ``run_dir`` parameter's folder
(default: a temporary folder).  Inputs ``percept[i]`` and ``goal``; outputs
``action[j]`` and the learner's counters; parameter ``episode`` (tunable: setting
it starts a new episode).
"""

from __future__ import annotations

import argparse
import json
import sqlite3
import tempfile
from contextlib import closing
from pathlib import Path

from astrobaby.cosim.errors import ParameterError
from astrobaby.cosim.export import ExportError, export_fmu, parse_params
from astrobaby.cosim.params import merged, validate

from .knowledge import check_file, connect_read_only
from .parameters import LearnerParams

__all__ = ["cmd_controller", "export_controller", "learner_parameters"]

TYPE = "schema-learner"
DEFAULT_OUT = Path("fmus/build/AstroBabyController.fmu")


def cmd_controller(args: argparse.Namespace) -> int:
    check_file(args.kb)
    params, where = learner_parameters(args.kb, args.scenario, args.component, parse_params(args.param))
    out = export_controller(args.kb, params, args.output, args.frozen, where)
    print(f"{'frozen' if args.frozen else 'learning'} controller FMU ({where}, knowledge {args.kb}) -> {out}")
    return 0


def learner_parameters(kb: Path, scenario: Path | None, component: str | None, overrides: dict) -> tuple[dict, str]:
    """The learner's parameters for ``kb`` (see the module docstring) and where they come from."""
    from astrobaby.cosim.scenario import component_seed, load_scenario

    raw, where, seed = {}, f"{kb}", None
    summary = kb.parent / "summary.json"
    if scenario is None and summary.is_file():
        try:
            info = json.loads(summary.read_text(encoding="utf-8"))
        except json.JSONDecodeError as exc:
            raise ExportError(f"{summary}: not JSON ({exc.msg}, line {exc.lineno})") from None
        if info.get("channel_permutation"):
            raise ExportError(
                f"{summary}: the run permuted the learner's channels (channel_permutation); "
                "an exported controller would see them unpermuted"
            )
        if info.get("scenario_file"):
            scenario, seed = Path(info["scenario_file"]), info.get("seed")
            if not scenario.is_file():
                raise ExportError(f"{summary}: its scenario {scenario} does not exist; give --scenario")
    if scenario is not None:
        sc = load_scenario(scenario)
        names = [n for n, c in sc.spec.components.items() if c.type == TYPE and (component in (None, n))]
        if len(names) != 1:
            which = f"called {component!r}" if component else f"({len(names)} found; name one with --component)"
            raise ExportError(f"{scenario}: no single {TYPE} component {which}")
        raw = dict(sc.spec.components[names[0]].parameters)
        raw.setdefault("seed", component_seed(sc.spec.seed if seed is None else seed, names[0]))
        where = f"{scenario}: components.{names[0]}"
    else:
        meta = _meta(kb)
        raw = {"percept_size": meta.get("percept_size"), "action_size": meta.get("action_size")}
        if None in raw.values():
            raise ExportError(
                f"knowledge base {kb}: it does not say its channel counts and there is no "
                "scenario to take them from; give --scenario"
            )
    raw = merged(raw, overrides)
    for key in ("run_dir", "resume", "frozen"):
        raw.pop(key, None)
    try:
        params = validate(LearnerParams, raw)
    except ParameterError as exc:
        field = ".".join(map(str, exc.path))
        raise ExportError(f"{where}: parameters.{field}: {exc.message}") from None
    meta = _meta(kb)
    if (meta.get("percept_size"), meta.get("action_size")) not in (
        (None, None),
        (params.percept_size, params.action_size),
    ):
        raise ExportError(
            f"knowledge base {kb}: made for {meta.get('percept_size')} percept and "
            f"{meta.get('action_size')} action channels, the learner of {where} has "
            f"{params.percept_size} and {params.action_size}"
        )
    return raw, where


def _meta(kb: Path) -> dict:
    """The knowledge base's meta table, read only."""
    with closing(connect_read_only(kb)) as db:
        rows = db.execute("SELECT key, value FROM meta").fetchall()
    out = {}
    for key, value in rows:
        try:
            out[key] = json.loads(value)
        except json.JSONDecodeError:
            out[key] = value
    return out


def export_controller(kb: Path, parameters: dict, out: Path, frozen: bool, where: str = "") -> Path:
    """Write the learner with ``parameters`` and the knowledge base ``kb`` as an FMU at ``out``."""
    check_file(kb)
    parameters = dict(parameters, frozen=bool(frozen))
    name = parameters.get("knowledge_base", "kb.sqlite")
    with tempfile.TemporaryDirectory(prefix="astrobaby-kb-") as tmp:
        copy = Path(tmp) / name
        with closing(connect_read_only(kb)) as src, closing(sqlite3.connect(copy)) as dst:
            src.backup(dst)  # a consistent copy, a live WAL included
        return export_fmu(
            out,
            "AstroBabyController",
            TYPE,
            parameters,
            where=where or str(kb),
            description=(
                "Astro-baby schema learner, " + ("frozen" if frozen else "still learning") + f", knowledge from {kb}"
            ),
            tunable=("episode",),
            run_files={name: copy},
        )
