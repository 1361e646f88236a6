"""Property-based tests of broken FMUs (docs/reliability.md): random bytes, and mutations of the
project's ``ode`` test FMU (FMI 2 and 3 co-simulation, FMI 2 model exchange), as the ``fmu``
component of a tiny scenario given to ``astrobaby validate`` and ``astrobaby run`` (3 steps) in
this process.  Whatever the file: exit code 0, or 2 with one line on stderr; never a traceback;
each command in a few seconds (a hang ends the test process: :data:`properties.HANG`).

The mutations: random bytes (some with a zip's magic number); the FMU cut short; bytes of the zip
overwritten; its ``modelDescription.xml`` mutated (lines deleted or duplicated, characters flipped,
attribute values replaced, cut short, entity definitions added) or missing; its members removed,
renamed or added; its binary replaced so that ``dlopen`` refuses it or it loads whole -- random
bytes, cut short, its ELF identification or type changed, emptied, the other FMI version's binary.
A binary whose *code* is damaged is not among them: it can load and then crash this process, which
no check before loading can see (docs/reliability.md).
"""

import collections
import io
import re
import textwrap
import zipfile
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from properties import SETTINGS, cli, examples

SOURCES = [("ode", 2, None), ("ode", 3, None), ("ode", 2, "model_exchange_only")]


@pytest.fixture(scope="module")
def sources(build_fmu) -> dict[str, bytes]:
    return {f"{n}-fmi{fmi}{'-' + v if v else ''}": build_fmu(n, fmi, v).read_bytes() for n, fmi, v in SOURCES}


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    """A scenario that runs ``m.fmu`` next to it for 3 steps, its input fed and a start value set."""
    folder = tmp_path_factory.mktemp("fmu_properties")
    (folder / "s.yaml").write_text(
        textwrap.dedent(
            """\
            name: broken_fmu
            step: 0.1
            stop: {steps: 3}
            components:
              src: {type: schedule, parameters: {time: [0], signals: {u: [0.5]}}}
              m: {type: fmu, parameters: {fmu: m.fmu, start: {a: 2.0}}}
            connections: [m.u <- src.u]
            """
        )
    )
    return folder


def members(raw: bytes) -> dict[str, bytes]:
    with zipfile.ZipFile(io.BytesIO(raw)) as z:
        return {n: z.read(n) for n in z.namelist()}


def zipped(files: dict[str, bytes]) -> bytes:
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in files.items():
            z.writestr(name, data)
    return out.getvalue()


# fmt: off
VALUES = [
    "", "-1", "0", "1", "2", "3", "4", "5", "6", "7", "4294967296", "1e999", "nan", "x", "true", "false", "&amp;",
    "input", "output", "parameter", "local", "independent", "fixed", "tunable", "continuous", "discrete", "exact",
    "calculated", "approx", "Float64", "{00000000-0000-0000-0000-000000000000}", "ode", "other", "1.0", "2.0", "3.0",
]
# fmt: on
ATTRIBUTE = re.compile(rb'="[^"]*"')
BOMB = (
    b'<!DOCTYPE fmiModelDescription [<!ENTITY a "aaaaaaaaaa">'
    + b"".join(f'<!ENTITY {c} "{("&" + p + ";") * 10}">'.encode() for p, c in zip("abcdefgh", "bcdefghi"))
    + b"]>\n"
)


@st.composite
def description(draw, xml: bytes) -> bytes:
    """``modelDescription.xml`` with one to three changes."""
    for _ in range(draw(st.integers(1, 3))):
        lines = xml.splitlines(keepends=True) or [b""]
        i = draw(st.integers(0, len(lines) - 1))
        op = draw(st.sampled_from(["delete", "duplicate", "flip", "attribute", "attribute", "cut", "entities"]))
        if op == "delete":
            del lines[i]
        elif op == "duplicate":
            lines.insert(i, lines[i])
        elif op == "flip":
            k = draw(st.integers(0, max(0, len(lines[i]) - 1)))
            char = draw(st.one_of(st.sampled_from(list('<>/="&; \n')), st.characters()))
            lines[i] = lines[i][:k] + char.encode("utf-8", "surrogatepass") + lines[i][k + 1 :]
        elif op == "attribute":
            spans = [m.span() for m in ATTRIBUTE.finditer(lines[i])]
            if spans:
                a, b = draw(st.sampled_from(spans))
                lines[i] = lines[i][:a] + f'="{draw(st.sampled_from(VALUES))}"'.encode() + lines[i][b:]
        elif op == "cut":
            xml = xml[: draw(st.integers(0, len(xml)))]
            continue
        else:  # entities: a billion laughs, or an entity that is not defined
            head, sep, rest = xml.partition(b"?>\n")
            bomb = BOMB if draw(st.booleans()) else b""
            lines = [head + sep + bomb + rest.replace(b'description="', b'description="&i;&undefined;', 1)]
        xml = b"".join(lines)
    return xml


@st.composite
def binary(draw, so: bytes, other: bytes) -> bytes:
    """A binary ``dlopen`` refuses, or one that loads whole (the other FMI version's)."""
    op = draw(st.sampled_from(["random", "elf random", "cut", "identification", "type", "empty", "other"]))
    if op == "random":
        return draw(st.binary(max_size=4096))
    if op == "elf random":
        return b"\x7fELF\x02\x01\x01" + draw(st.binary(max_size=4096))
    if op == "cut":
        return so[: draw(st.integers(0, len(so) - 1))]
    if op == "identification":  # class, byte order, version, OS ABI
        k = draw(st.integers(4, 7))
        return so[:k] + bytes([draw(st.integers(0, 255).filter(lambda b: b != so[k]))]) + so[k + 1 :]
    if op == "type":  # e_type, e_machine
        k = draw(st.integers(16, 19))
        return so[:k] + bytes([draw(st.integers(0, 255).filter(lambda b: b != so[k]))]) + so[k + 1 :]
    return b"" if op == "empty" else other


@st.composite
def broken_fmus(draw, sources: dict[str, bytes]) -> tuple[str, bytes]:
    """A kind of damage and the bytes of a broken FMU."""
    name = draw(st.sampled_from(sorted(sources)))
    raw = sources[name]
    kind = draw(st.sampled_from(["random", "cut", "overwritten", "description", "members", "binary", "binary"]))
    if kind == "random":
        return kind, draw(st.sampled_from([b"", b"PK\x03\x04", b"PK\x05\x06"])) + draw(st.binary(max_size=2000))
    if kind == "cut":
        return kind, raw[: draw(st.integers(0, len(raw) - 1))]
    if kind == "overwritten":
        out = bytearray(raw)
        for _ in range(draw(st.integers(1, 8))):
            k = draw(st.integers(0, len(out) - 1))
            chunk = draw(st.binary(min_size=1, max_size=8))
            out[k : k + len(chunk)] = chunk
        return kind, bytes(out[: len(raw)])
    files = members(raw)
    (so,) = [n for n in files if n.endswith(".so")]
    if kind == "description":
        files["modelDescription.xml"] = draw(description(files["modelDescription.xml"]))
    elif kind == "binary":
        (other,) = [
            d for n, d in members(sources["ode-fmi3" if "fmi2" in name else "ode-fmi2"]).items() if n.endswith(".so")
        ]
        files[so] = draw(binary(files[so], other))
    else:
        op = draw(st.sampled_from(["remove", "rename", "add"]))
        target = draw(st.sampled_from(sorted(files)))
        if op == "remove":
            del files[target]
        elif op == "rename":
            new = draw(
                st.sampled_from(
                    [
                        "modelDescription.XML",
                        "binaries/linux64/ode.so",
                        "binaries/x86_64-linux/ode.so",
                        "binaries/win64/ode.dll",
                        "../escape.xml",
                        "/abs.so",
                        "x/" + target,
                    ]
                )
            )
            files[new] = files.pop(target)
        else:
            files[
                draw(st.sampled_from(["resources/a.txt", "documentation/index.html", "binaries/linux64/extra.so"]))
            ] = draw(st.binary(max_size=100))
    return kind, zipped(files)


def test_the_unbroken_fmus_run(sources, folder):
    """The mutants' parents run: what a mutation breaks is the mutation's doing."""
    for name, raw in sources.items():
        (folder / "m.fmu").write_bytes(raw)
        assert (
            cli(["run", str(folder / "s.yaml"), "-o", str(folder / "run"), "--overwrite", "--no-progress"])[0] == 0
        ), name


def test_broken_fmus_give_ok_or_one_line(sources, folder):
    """``validate`` and ``run`` on a broken FMU: valid and run, or refused in one line.  What ``validate``
    accepts may still fail in ``run`` (it does not load the binary), but in one line too."""
    counts: collections.Counter = collections.Counter()
    errors: collections.Counter = collections.Counter()

    @settings(SETTINGS, max_examples=examples(150))
    @given(broken_fmus(sources))
    def check(example):
        kind, raw = example
        (folder / "m.fmu").write_bytes(raw)
        code, _, err = cli(["validate", str(folder / "s.yaml")])
        if code == 0:
            code, _, err = cli(
                ["run", str(folder / "s.yaml"), "-o", str(folder / "run"), "--overwrite", "--no-progress"]
            )
            counts[f"{kind}: validated, {'ran' if code == 0 else 'failed to run'}"] += 1
        else:
            counts[f"{kind}: refused"] += 1
        if code:
            errors[re.sub(r"\d+", "#", err.split("m.fmu: ", 1)[-1])[:70]] += 1

    check()
    print(f"broken FMUs: {sum(counts.values())} examples, {sorted(counts.items())}")
    print(f"their errors: {errors.most_common(12)}")


@pytest.mark.parametrize("name", ["ode-fmi2", "ode-fmi3"])
def test_a_binary_cut_short_is_refused_before_it_is_loaded(sources, folder, name):
    """dlopen maps a library cut short and the first touch beyond its end was a SIGBUS (exit -7, not a
    word): it is refused when the FMU is opened, by ``validate`` too."""
    files = members(sources[name])
    (so,) = [n for n in files if n.endswith(".so")]
    files[so] = files[so][:1000]
    (folder / "m.fmu").write_bytes(zipped(files))
    for args in (
        ["validate", str(folder / "s.yaml")],
        ["run", str(folder / "s.yaml"), "-o", str(folder / "run"), "--overwrite"],
    ):
        code, _, err = cli(args)
        assert code == 2 and re.search(
            rf"its binary {so} is cut short \(segment 0 ends at byte \d+, the file has 1000\)$", err
        )
