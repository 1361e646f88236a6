"""cosim/yamlsrc.py: the loader takes data and nothing else -- not UTF-8, NUL bytes, recursive aliases,
alias bombs and deep nesting are one line each, with the file and the line; YAML 1.2 floats."""

import time
import tracemalloc

import pytest

from astrobaby.cosim.cli import main
from astrobaby.cosim.errors import ScenarioError
from astrobaby.cosim.yamlsrc import MAX_ALIAS_NODES, MAX_DEPTH, load, loads


def refused(raw: bytes, tmp_path, capsys) -> str:
    """The one line ``astrobaby validate`` prints for a file holding ``raw`` (exit code 2)."""
    path = tmp_path / "s.yaml"
    path.write_bytes(raw)
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err.removeprefix("astrobaby: error: ").rstrip("\n").replace(str(path), "s.yaml")


def test_text_that_is_not_utf8_is_named_by_line_and_column(tmp_path, capsys):
    assert refused(b"name: x\nstep: 0.1\ndescription: caf\xe9\n", tmp_path, capsys) == (
        "s.yaml:3: not UTF-8 text (byte 0xe9 at column 17)"
    )


@pytest.mark.parametrize(
    "raw, message",
    [
        (b"name: x\nstep: 0.1\0\n", "s.yaml:2: a NUL byte is not allowed in YAML"),
        (b"name: x\n\ndescription: a\x07b\n", "s.yaml:3: the control character U+0007 is not allowed in YAML"),
    ],
)
def test_characters_yaml_forbids_are_named_by_line(tmp_path, capsys, raw, message):
    assert refused(raw, tmp_path, capsys) == message


def test_a_recursive_alias_is_refused_at_its_line(tmp_path, capsys):
    assert refused(b"name: x\na: &a [1, *a]\n", tmp_path, capsys) == (
        "s.yaml:2: recursive alias *a (it names a node that holds it)"
    )
    assert refused(b"a: &a\n  b:\n    c: *a\n", tmp_path, capsys) == (
        "s.yaml:3: recursive alias *a (it names a node that holds it)"
    )


def bomb(levels: int = 9, width: int = 10) -> str:
    """A "billion laughs" header: a0 holds ``width`` scalars, each a_k ``width`` aliases of a_(k-1)."""
    lines = [f"a0: &a0 [{', '.join(['lol'] * width)}]"]
    lines += [f"a{k}: &a{k} [{', '.join([f'*a{k - 1}'] * width)}]" for k in range(1, levels)]
    return "\n".join(lines) + "\nname: x\n"


def test_alias_expansion_beyond_the_bound_is_refused_quickly_and_in_little_memory():
    text = bomb()  # 10**9 nodes expanded from ~540 bytes
    tracemalloc.start()
    t0 = time.perf_counter()
    with pytest.raises(ScenarioError) as exc:
        loads(text, "bomb.yaml")
    seconds = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert str(exc.value) == f"bomb.yaml:4: alias *a2: aliases expand the document by more than {MAX_ALIAS_NODES} nodes"
    assert seconds < 1.0 and peak < 10e6, (seconds, peak)


def test_aliases_that_share_settings_are_data():
    """The rl-zoo pattern (STYLE.md): a block of defaults merged with ``<<: *defaults``, one line overridden."""
    data, lines = loads("base: &base {lr: 0.1, n: 3}\nfast:\n  <<: *base\n  lr: 0.5\nlist: [*base, *base]\n")
    assert data["fast"] == {"lr": 0.5, "n": 3}
    assert data["list"] == [{"lr": 0.1, "n": 3}] * 2
    assert lines.line(("fast", "lr")) == 4
    loads("a: &a [" + ", ".join(["1"] * 99) + "]\nb: [" + ", ".join(["*a"] * 100) + "]\n")  # 10 000 nodes: fine


def test_nesting_deeper_than_the_bound_is_refused():
    loads("a: " + "[" * (MAX_DEPTH - 1) + "]" * (MAX_DEPTH - 1))
    with pytest.raises(ScenarioError, match=rf"^t.yaml:1: nested deeper than {MAX_DEPTH} levels$"):
        loads("a: " + "[" * 5000 + "]" * 5000, "t.yaml")
    deep = "a: &a " + "[" * 60 + "]" * 60 + "\nb: " + "[" * 50 + "*a" + "]" * 50 + "\n"
    with pytest.raises(ScenarioError, match=rf"^t.yaml:2: alias \*a: nested deeper than {MAX_DEPTH} levels$"):
        loads(deep, "t.yaml")


@pytest.mark.parametrize(
    "text, value",
    [
        ("1e-4", 1e-4),
        ("1E5", 1e5),
        ("+2e3", 2e3),
        ("2.5e3", 2.5e3),
        (".5e-3", 5e-4),
        ("1.0e+308", 1e308),
        ("5", 5),
        ("1.5", 1.5),
        ("'1e-4'", "1e-4"),
        ("1e", "1e"),
        ("e5", "e5"),
    ],
)
def test_floats_in_exponent_form_are_floats_as_in_yaml_1_2(text, value):
    got = loads(f"a: {text}")[0]["a"]
    assert got == value and type(got) is type(value)


@pytest.mark.parametrize(
    "text, message",
    [
        ("a: 2001-13-45", "t.yaml:1: cannot read '2001-13-45' as timestamp: month must be in 1..12"),
        ("a:\n  b: 0x_", "t.yaml:2: cannot read '0x_' as int: invalid literal for int() with base 16: ''"),
        ("? [a, b]\n: 1", "t.yaml:1: a key must be a plain value, not a list or a mapping"),
        ("a: &x 1\nb: *y", "t.yaml:2: YAML syntax error: found undefined alias 'y'"),
    ],
)
def test_values_pyyaml_cannot_convert_are_one_line(text, message):
    with pytest.raises(ScenarioError) as exc:
        loads(text, "t.yaml")
    assert str(exc.value) == message


def test_load_reads_bytes_and_names_the_file(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_bytes("name: café\n".encode())
    assert load(path)[0] == {"name": "café"}


def test_a_key_that_is_no_plain_name_is_quoted_in_the_field_path():
    """A key may hold a newline (``? '0\\n'``): the error stays one line."""
    from astrobaby.cosim.scenario import scenario_from_text
    from astrobaby.cosim.yamlsrc import format_path

    assert format_path(("components", "robot", "x", 0)) == "components.robot.x[0]"
    assert format_path(("stop", "0\n", "a b", "x-y_z")) == "stop.'0\\n'.'a b'.x-y_z"
    with pytest.raises(ScenarioError) as exc:
        scenario_from_text("name: x\n? '0\n\n  '\n: null\n", "t.yaml")
    assert str(exc.value) == "t.yaml:2: '0\\n': unknown field"
