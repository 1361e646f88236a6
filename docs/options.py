"""The option references of docs/learner.md and docs/plant.md, generated from the parameter models.

Each reference is a Markdown table (name, type, default, description) between two markers::

    <!-- options: LearnerParams -->
    ...generated...
    <!-- /options -->

The description of a field is its pydantic ``description`` (``Field(description=...)``). Rewrite the tables after changing a parameter, and check them
(tests/test_docs.py does)::

    python docs/options.py            # rewrite the tables in place
    python docs/options.py --check    # exit 1 if a table is not what the models say
"""

from __future__ import annotations

import argparse
import re
import sys
import types
import typing
from pathlib import Path

import annotated_types
import pydantic
from pydantic_core import PydanticUndefined

from astrobaby.controller import decomposition_params
from astrobaby.controller import parameters as learner_parameters
from astrobaby.cosim.params import Params
from astrobaby.plant import parameters as plant_parameters

__all__ = ["MODULES", "DOCS", "models", "table", "presets", "render", "main"]

HERE = Path(__file__).resolve().parent
#: the modules whose models are documented, and the page their tables are on
MODULES = (learner_parameters, decomposition_params, plant_parameters)
DOCS = (HERE / "learner.md", HERE / "plant.md")
BLOCK = re.compile(r"(<!-- options: (\w+) -->\n)(.*?)(<!-- /options -->)", re.S)
PRESETS = re.compile(r"(<!-- presets -->\n)(.*?)(<!-- /presets -->)", re.S)


def models() -> dict[str, type[Params]]:
    """Every parameter model defined in :data:`MODULES`, by class name."""
    out = {}
    for module in MODULES:
        for name, obj in vars(module).items():
            if isinstance(obj, type) and issubclass(obj, Params) and obj.__module__ == module.__name__:
                out[name] = obj
    return out


def _flat(meta) -> list:
    """Constraint objects, with those inside a ``Field(...)`` of an ``Annotated`` taken out."""
    out = []
    for m in meta:
        out += m.metadata if isinstance(m, pydantic.fields.FieldInfo) else [m]
    return [m for m in out if isinstance(m, annotated_types.BaseMetadata)]


def _constraints(meta) -> list[str]:
    out = []
    for m in _flat(meta):
        for key, sign in (("gt", ">"), ("ge", "≥"), ("lt", "<"), ("le", "≤")):
            value = getattr(m, key, None)
            if value is not None:
                out.append(f"{sign} {value:g}")
    return out


def _length(meta) -> tuple[int | None, int | None]:
    lo = hi = None
    for m in _flat(meta):
        lo = m.min_length if isinstance(m, annotated_types.MinLen) else lo
        hi = m.max_length if isinstance(m, annotated_types.MaxLen) else hi
    return lo, hi


def type_name(t, meta=()) -> str:
    """A short, readable name of an annotation (with its constraints)."""
    meta = list(meta)
    origin = typing.get_origin(t)
    if origin is typing.Annotated:
        inner, *more = typing.get_args(t)
        return type_name(inner, [*meta, *more])
    if origin in (typing.Union, types.UnionType):
        return " or ".join(type_name(a) for a in typing.get_args(t)) + _suffix(meta)
    if origin is typing.Literal:
        return " or ".join(f'"{a}"' for a in typing.get_args(t))
    lo, hi = _length(meta)
    if origin is tuple:
        item = type_name(typing.get_args(t)[0])
        return f"{lo} {item}s" if lo is not None and lo == hi else f"{item}s"
    if origin is list:
        item = type_name(typing.get_args(t)[0])
        return f"list of {item}" + (f" (at least {lo})" if lo else "")
    if t is type(None):
        return "null"
    if isinstance(t, type) and issubclass(t, pydantic.BaseModel):
        return t.__name__
    if t is str and lo:
        return "string (non-empty)"
    name = {float: "float", int: "int", bool: "bool", str: "string"}.get(t, getattr(t, "__name__", str(t)))
    return name + _suffix(meta)


def _suffix(meta) -> str:
    c = _constraints(meta)
    return f" {', '.join(c)}" if c else ""


def _yaml(v) -> str:
    """A default as a scenario would write it."""
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_yaml(x) for x in v) + "]"
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, pydantic.BaseModel):
        changed = {k: getattr(v, k) for k, f in type(v).model_fields.items() if getattr(v, k) != _default(f)}
        if not changed:
            return "{}"
        return "{" + ", ".join(f"{k}: {_yaml(x)}" for k, x in changed.items()) + "}"
    if isinstance(v, str):
        return v
    return repr(v)


def _default(f: pydantic.fields.FieldInfo):
    if f.default_factory is not None:
        return f.default_factory()
    return f.default


def _markdown(text: str) -> str:
    """A docstring as one table cell: reST roles and double backticks to Markdown, pipes escaped."""
    text = re.sub(r":\w+:`~?([^`]+)`", r"`\1`", text)
    text = text.replace("``", "`")
    return " ".join(text.split()).replace("|", "\\|")


def table(model: type[pydantic.BaseModel]) -> str:
    """The Markdown table of ``model``'s fields."""
    rows = ["| name | type | default | description |", "| --- | --- | --- | --- |"]
    for name, f in model.model_fields.items():
        if f.is_required():
            default = "required"
        else:
            value = _default(f)
            default = "" if value is PydanticUndefined else f"`{_yaml(value)}`"
        t = type_name(f.annotation, f.metadata).replace("|", "\\|")
        rows.append(f"| `{name}` | {t} | {default} | {_markdown(f.description or '')} |")
    return "\n".join(rows) + "\n"


def render(text: str) -> str:
    """``text`` with every options block rewritten from the models."""
    known = models()

    def block(m: re.Match) -> str:
        name = m.group(2)
        if name not in known:
            raise KeyError(f"options block for {name!r}: no such model in {[mod.__name__ for mod in MODULES]}")
        return m.group(1) + table(known[name]) + m.group(4)

    return PRESETS.sub(lambda m: m.group(1) + presets() + m.group(3), BLOCK.sub(block, text))


def presets() -> str:
    """The learner's presets as a Markdown table: name, then each group's values as YAML."""
    rows = ["| preset | values over the defaults |", "| --- | --- |"]
    for name, groups in learner_parameters.PRESETS.items():
        values = "<br>".join(
            f"`{group}: {{" + ", ".join(f"{k}: {_yaml(v)}" for k, v in fields.items()) + "}`"
            for group, fields in groups.items()
        )
        rows.append(f"| `{name}` | {values} |")
    return "\n".join(rows) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Generate the option references in docs/ from the parameter models.")
    ap.add_argument("--check", action="store_true", help="exit 1 if a reference differs, write nothing")
    args = ap.parse_args(argv)
    stale = []
    for path in DOCS:
        text = path.read_text(encoding="utf-8")
        new = render(text)
        if new != text:
            stale.append(path)
            if not args.check:
                path.write_text(new, encoding="utf-8")
    for path in stale:
        print(f"{path}: {'differs from the parameter models' if args.check else 'rewritten'}")
    return 1 if stale and args.check else 0


if __name__ == "__main__":
    sys.exit(main())
