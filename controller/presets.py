"""The learner's named, versioned presets, and where learner v1's flat option names went.

A preset is an older configuration that a scenario still wants, written as the values it sets
over the defaults (group by group, as a scenario's learner block would); ``preset: plane-v1``
in a block puts them in place of the defaults, and the block's own keys go on top
(:class:`~astrobaby.controller.parameters.LearnerParams`).  docs/learner.md's table of them is
generated from :data:`PRESETS`.
"""

from __future__ import annotations

from typing import Any

__all__ = ["PRESETS", "MOVED"]

#: named, versioned configurations older than the defaults, by name: nested values over the defaults
PRESETS: dict[str, dict[str, dict[str, Any]]] = {
    # learner v1's defaults (one goal per level, no attention): with it, and its keys regrouped, a
    # learner v1 scenario runs as it did
    "defaults-v1": {
        "perception": {"context_change": False, "min_depth": 1, "refine": 8.0},
        "bootstrap": {"hold": 2, "per_level": False},
        "decision": {"significance": 0.0, "typical_desired": None},
        "generalization": {"min_schemata": 600, "fuzzy": 0.6, "simplicity": 0.15, "peak_window": None},
        "decomposition": {
            "mode": "goal",
            "met_fraction": 1.0,
            "pursue_met": False,
            "others": "random",
            "refine_goals": False,
            "anticipation": 0.0,
            "goal_anticipation": 0.0,
        },
        "attention": {"focus": None, "explored": False, "progress_window": None},
        "pruning": {"bayes": False},
    },
    # the plane's configuration of 2026-12-13 (docs/notebook.md): the sub-goals one at a time, the
    # other channels on their learned quiet command
    "plane-v1": {
        "generalization": {"min_schemata": 600, "fuzzy": 0.6, "simplicity": 0.15, "peak_window": None},
        "decomposition": {
            "mode": "string",
            "met_fraction": 1.0,
            "others": "quiet",
            "refine_goals": False,
            "goal_anticipation": 0.0,
        },
        "attention": {"explored": False, "progress_window": None},
        "pruning": {"bayes": False},
    },
    # the earlier 3-D settings of 2026-12-13 (scenarios/beacon_3d.yaml; what they learn and do not:
    # docs/experiments.md)
    "space-v1": {
        "perception": {"bins": 2.0, "lag": 4, "calibration_steps": 2000, "context_change": False, "refine": 8.0},
        "bootstrap": {"explore": "doublet", "per_level": False},
        "abduction": {"reencounter": True},
        "decision": {"significance": 2.0},
        "generalization": {"min_schemata": 600, "fuzzy": 0.6, "simplicity": 0.15, "peak_window": None},
        "decomposition": {
            "mode": "string",
            "anticipation": 3.0,
            "goal_anticipation": 0.0,
            "pursue_met": False,
            "others": "random",
            "refine_goals": False,
        },
        "attention": {"focus": 0.6, "explored": False, "progress_window": None},
        "pruning": {"bayes": False},
    },
}

#: learner v1's flat option names, and where each lives now
MOVED = {
    **{k: f"perception.{k}" for k in ("bins", "lag", "context_change", "calibration_steps", "scales", "min_depth")},
    "refine": "perception.refine",
    "hold": "bootstrap.hold",
    "explore": "bootstrap.explore",
    "level_bootstrap": "bootstrap.per_level",
    **{k: f"abduction.{k}" for k in ("desired", "schema_scale", "reencounter")},
    **{k: f"decision.{k}" for k in ("min_evidence", "significance", "typical_desired")},
    **{
        k: f"generalization.{k}"
        for k in (
            "random_moves",
            "min_schemata",
            "fuzzy",
            "share",
            "cover",
            "max_bad_inside",
            "simplicity",
            "max_levels",
        )
    },
    "generalize_every": "generalization.every",
    "sequence": "decomposition.mode (string)",
    "parallel": "decomposition.mode (parallel)",
    "quiet": "decomposition.others (quiet, mid)",
    **{
        k: f"decomposition.{k}"
        for k in ("met_fraction", "pursue_met", "refine_goals", "anticipation", "goal_anticipation")
    },
    "focus": "attention.focus",
    "focus_explored": "attention.explored",
    "trials": "attention.trials",
    "bayes_pruning": "pruning.bayes",
    **{k: f"pruning.{k}" for k in ("kill_threshold", "promote", "min_trials")},
    "extend_plans": "nowhere: deleted (no scenario used it)",
    "evidence": "nowhere: deleted with extend_plans",
}
