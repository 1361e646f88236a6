"""Property-based tests of ``astrobaby validate`` (issue 16, point 4; docs/reliability.md).

Random mutations of every scenario in scenarios/ -- lines deleted, duplicated, replaced, re-indented;
characters flipped; random YAML scalars put in place of values; bytes that are not UTF-8; anchors,
aliases, recursive aliases and alias bombs -- and random YAML documents, fed to
``astrobaby.cosim.cli.main(["validate", path])`` in this process.  Whatever the input: exit code 0,
or 2 with one line on stderr; never a traceback; each example in well under a few seconds and a few
hundred MB.

The examples are fixed (``derandomize=True``, no example database), so a run is reproducible; set
``ASTROBABY_FUZZ_EXAMPLES`` for more (``ASTROBABY_FUZZ_EXAMPLES=5000 pytest tests/test_scenario_properties.py``):
each test then draws that many, a different set for each count.
"""

import collections
import json
import re
from pathlib import Path

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from properties import SETTINGS, cli, examples

from astrobaby.cosim import registry
from astrobaby.cosim.scenario import ScenarioSpec

SCENARIOS = sorted(p.name for p in (Path(__file__).resolve().parent.parent / "scenarios").glob("*.yaml"))


@pytest.fixture(scope="module")
def sources(built_root) -> dict[str, bytes]:
    """The shipped scenarios, read from a copy next to builds of the plant FMUs they name."""
    return {name: (built_root / "scenarios" / name).read_bytes() for name in SCENARIOS}


@pytest.fixture(scope="module")
def folder(built_root) -> Path:
    """Where a mutant is written: next to the copies, so that relative paths resolve as in the original.

    Every component package is imported first: an unknown type imports them all, once, to list the known
    ones (~4 s with analysis' baselines), which is no property of the example that happens to be first.
    """
    registry.load_plugins()
    return built_root / "scenarios"


def validate(path: Path, raw: bytes) -> tuple[int, str, str]:
    """``astrobaby validate`` on a file holding ``raw`` (see :func:`properties.cli`)."""
    path.write_bytes(raw)
    code, out, err = cli(["validate", str(path)])
    assert code == 2 or (err == "" and ": ok (" in out), (out, err)
    return code, out, err


# -- text mutations of the shipped scenarios --------------------------------------------------------

#: YAML scalars that have been trouble somewhere: special floats, extremes, strings that look like numbers,
#: YAML 1.1 booleans, dates, tags, aliases, indicators
# fmt: off
SPECIAL = [
    ".inf", "-.inf", ".nan", "1e308", "1.0e+308", "-1e308", "1e-320", "5e-324", "0", "-1", "0.0", "1e-4",
    "2147483648", "18446744073709551616", "'5'", '"1.5"', "true", "false", "yes", "off", "null", "~", "''", "[]",
    "{}", "[1, 2]", "{a: 1}", "2001-12-14", "2001-13-45", "0x_", "0b", "0o17", "1:30", "!!binary aGk=", "!!set {a}",
    "!!str 5", "!!float x", "!!int 1.5", "!!python/object:os.system x", "<<", "*undefined", "&anchor", "|", ">",
    "- x", "? x", "@", "`", "%", "#", '"\\x00"', "'\\t'", '"\\ud800"',
]
# fmt: on
SCALARS = st.one_of(
    st.integers(-(2**70), 2**70).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(SPECIAL),
    st.text(max_size=12).map(json.dumps),
)

FLIPS = st.one_of(st.sampled_from(list(":-[]{},&*!|>'\"#%@`? \t\n0123456789.eE+")), st.characters())
LINE = st.integers(0, 10_000)


def _at(lines: list[bytes], i: int) -> int:
    return i % len(lines)


@st.composite
def mutation(draw, lines: list[bytes]) -> list[bytes]:
    """One random change of ``lines`` (the lines of a scenario file, with their ends)."""
    lines = list(lines) or [b"\n"]
    i = _at(lines, draw(LINE))
    op = draw(st.sampled_from(["delete", "duplicate", "replace", "indent", "flip", "scalar", "bytes", "alias"]))
    if op == "delete":
        del lines[i]
    elif op == "duplicate":
        lines.insert(i, lines[i])
    elif op == "replace":
        lines[i] = lines[_at(lines, draw(LINE))]
    elif op == "indent":
        lines[i] = draw(st.sampled_from([b"  ", b"    ", b"\t", b""])) + lines[i].lstrip(b" ")
    elif op == "flip":
        k = draw(st.integers(0, max(0, len(lines[i]) - 1)))
        lines[i] = lines[i][:k] + draw(FLIPS).encode("utf-8", "surrogatepass") + lines[i][k + 1 :]
    elif op == "scalar":
        key, sep, _ = lines[i].partition(b": ")
        value = draw(SCALARS).encode("utf-8", "surrogatepass")
        lines[i] = (key + sep + value + b"\n") if sep else (lines[i].rstrip(b"\n") + b" " + value + b"\n")
    elif op == "bytes":
        k = draw(st.integers(0, len(lines[i])))
        lines[i] = lines[i][:k] + draw(st.binary(min_size=1, max_size=4)) + lines[i][k:]
    else:
        lines = draw(aliased(lines, i))
    return lines


@st.composite
def aliased(draw, lines: list[bytes], i: int) -> list[bytes]:
    """Anchors and aliases: one value anchored and used elsewhere, a recursive alias, or a bomb header."""
    kind = draw(st.sampled_from(["share", "recursive", "bomb", "undefined"]))
    if kind == "share":
        key, sep, value = lines[i].partition(b": ")
        if sep:
            lines[i] = key + b": &x " + value
        j = _at(lines, draw(LINE))
        key, sep, _ = lines[j].partition(b": ")
        lines[j] = (key + b": *x\n") if sep else lines[j]
    elif kind == "recursive":
        lines.insert(i, b"loop: &r [1, *r]\n" if draw(st.booleans()) else b"loop: &r {a: *r}\n")
    elif kind == "bomb":
        levels, width = draw(st.integers(2, 9)), draw(st.integers(2, 10))
        header = [b"b0: &b0 [" + b", ".join([b"lol"] * width) + b"]\n"]
        header += [f"b{k}: &b{k} [{', '.join([f'*b{k - 1}'] * width)}]\n".encode() for k in range(1, levels)]
        lines[i:i] = header
    else:
        lines.insert(i, b"nothing: *nowhere\n")
    return lines


@st.composite
def mutants(draw, sources: dict[str, bytes]) -> tuple[str, bytes]:
    name = draw(st.sampled_from(SCENARIOS))
    lines = sources[name].splitlines(keepends=True)
    for _ in range(draw(st.integers(1, 3))):
        lines = draw(mutation(lines))
    return name, b"".join(lines)


def test_every_shipped_scenario_validates_unchanged(sources, folder):
    """The mutants' parents are valid: what a mutation breaks is the mutation's doing."""
    for name, raw in sources.items():
        assert validate(folder / f"_copy_{name}", raw)[0] == 0, name


def test_mutated_scenarios_give_ok_or_one_line(sources, folder):
    """Text mutations of the shipped scenarios: valid, or refused in one line."""
    counts = {0: 0, 2: 0}

    @settings(SETTINGS, max_examples=examples(300))
    @given(mutants(sources))
    def check(mutant):
        name, raw = mutant
        counts[validate(folder / "_mutant.yaml", raw)[0]] += 1

    check()
    print(f"mutants: {sum(counts.values())} examples, {counts[0]} valid, {counts[2]} one-line errors")


NUMBER = re.compile(rb"(?<=[\s\[,{:])-?[0-9][0-9.e+-]*(?=[\s\],}])")
NUMBERS = st.one_of(
    st.integers(-3, 20).map(str),
    st.integers(-(2**40), 2**40).map(str),
    st.floats(-1e3, 1e3).map(repr),
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
    st.sampled_from(["0", "0.0", "-0.0", "1e-300", "1e300", "2147483647", "1e-4", "1E3", ".inf", "-.inf", ".nan"]),
)


@st.composite
def numbers_changed(draw, sources: dict[str, bytes]) -> tuple[str, bytes]:
    """A shipped scenario with one to three of its numbers replaced by random numbers: often still valid."""
    name = draw(st.sampled_from(SCENARIOS))
    lines = sources[name].splitlines(keepends=True)
    numbers = [(i, m.span()) for i, line in enumerate(lines) for m in NUMBER.finditer(line)]
    for _ in range(draw(st.integers(1, 3))):
        i, (a, b) = draw(st.sampled_from(numbers))
        lines[i] = lines[i][:a] + draw(NUMBERS).encode() + lines[i][b:]
        numbers = [(i, m.span()) for i, line in enumerate(lines) for m in NUMBER.finditer(line)]
    return name, b"".join(lines)


def test_what_validates_runs(sources, folder):
    """``validate`` accepts only what ``run`` can run: a changed scenario that validates runs three steps
    (exit 0, or 2 with one line: a run may still fail, as a NaN would, but never with a traceback).

    numpy's overflow warnings in the physics of absurd values (thrust 1e300 N) are let through and
    counted: the run then ends with the one-line non-finite error (docs/reliability.md)."""
    counts = {"refused": 0, "ran": 0, "failed": 0}
    failures: collections.Counter = collections.Counter()
    warned: list[str] = []

    @settings(SETTINGS, max_examples=examples(30))
    @given(numbers_changed(sources))
    def check(mutant):
        name, raw = mutant
        if validate(folder / "_changed.yaml", raw)[0] != 0:
            counts["refused"] += 1
            return
        code, _, err = cli(
            ["run", str(folder / "_changed.yaml"), "-o", str(folder / "_run"), "--steps", "3", "--no-progress"],
            warned,
        )
        counts["ran" if code == 0 else "failed"] += 1
        if code:
            failures[re.sub(r"[-+]?\d[\d.e+-]*", "#", err.split(": error: ")[1])[:90]] += 1

    check()
    print(f"changed values: {sum(counts.values())} examples, {counts}; failed runs: {failures.most_common()}")
    print(f"warnings in runs: {collections.Counter(warned).most_common()}")


# -- random YAML documents --------------------------------------------------------------------------

FIELDS = sorted(ScenarioSpec.model_fields) + ["type", "parameters", "low", "high", "time", "steps", "signals"]
KEYS = st.one_of(st.sampled_from(FIELDS), st.text(max_size=6))
LEAVES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(2**66), 2**66),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=10),
    st.sampled_from(["exudyn-robot", "schema-learner", "schedule", "fmu", "gauss-seidel", "jacobi", "a.x <- b.y"]),
)
TREES = st.recursive(
    LEAVES,
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(KEYS, inner, max_size=5)),
    max_leaves=25,
)


@st.composite
def documents(draw, sources: dict[str, bytes]) -> bytes:
    """A random tree, or a shipped scenario with random trees put at random places, as YAML."""
    if draw(st.booleans()):
        data = draw(st.dictionaries(KEYS, TREES, max_size=8))
    else:
        data = yaml.safe_load(sources[draw(st.sampled_from(SCENARIOS))])
        for _ in range(draw(st.integers(1, 3))):
            node = data
            while isinstance(node, (dict, list)) and node and draw(st.booleans()):
                keys = list(node) if isinstance(node, dict) else list(range(len(node)))
                key = draw(st.sampled_from(keys))
                if not isinstance(node[key], (dict, list)) or not node[key]:
                    break
                node = node[key]
            if isinstance(node, dict):
                key = draw(st.sampled_from(list(node)) if node and draw(st.booleans()) else KEYS)  # replace or add
                node[key] = draw(TREES)
            elif isinstance(node, list) and node:
                node[draw(st.integers(0, len(node) - 1))] = draw(TREES)
    return yaml.safe_dump(data, allow_unicode=draw(st.booleans()), sort_keys=False).encode("utf-8", "surrogatepass")


def test_random_documents_give_ok_or_one_line(sources, folder):
    """Random YAML documents, random bytes and random text: valid, or refused in one line."""
    counts = {0: 0, 2: 0}

    @settings(SETTINGS, max_examples=examples(200))
    @given(st.one_of(documents(sources), st.binary(max_size=200), st.text(max_size=200).map(str.encode)))
    def check(raw):
        counts[validate(folder / "_random.yaml", raw)[0]] += 1

    check()
    print(f"documents: {sum(counts.values())} examples, {counts[0]} valid, {counts[2]} one-line errors")
