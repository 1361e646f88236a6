"""The fmu component: FMI 2.0 and 3.0 co-simulation FMUs through fmpy, against analytic values."""

import csv
import json
import math
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from astrobaby.cosim.cli import main
from astrobaby.cosim.errors import FmuError, ParameterError
from astrobaby.cosim.fmu import fmu as make_fmu
from astrobaby.cosim.slave import StepStatus
from astrobaby.cosim.testing import check_slave


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize("fmi", [2, 3])
def test_ode_through_simulate_matches_the_analytic_solution(build_fmu, tmp_path, fmi):
    out = tmp_path / "out.csv"
    assert (
        main(["simulate", str(build_fmu("ode", fmi)), "-o", str(out), "--no-progress", "--start", "a=2.0", "x0=3"]) == 0
    )
    r = rows(out)
    assert list(r[0]) == ["time", "x", "y"]  # exact names, DefaultExperiment 0..3 s
    assert float(r[-1]["time"]) == pytest.approx(3.0)
    for row in r:
        t = float(row["time"])
        assert float(row["x"]) == pytest.approx(3.0 * math.exp(-2.0 * t), rel=1e-9)


@pytest.mark.parametrize("fmi", [2, 3])
def test_fmu_is_a_slave(build_fmu, fmi):
    check_slave(lambda: make_fmu("m", {"fmu": str(build_fmu("ode", fmi))}), inputs={"u": 0.5})


@pytest.mark.parametrize("fmi", [2, 3])
def test_input_csv_drives_the_fmu(build_fmu, tmp_path, fmi):
    inp = tmp_path / "in.csv"
    inp.write_text("time,u\n0,1.0\n3,1.0\n")
    out = tmp_path / "out.csv"
    assert (
        main(
            [
                "simulate",
                str(build_fmu("ode", fmi)),
                "--input",
                str(inp),
                "-o",
                str(out),
                "--no-progress",
                "--start",
                "x0=0",
                "--stop-time",
                "2",
                "--step-size",
                "0.5",
            ]
        )
        == 0
    )
    last = rows(out)[-1]
    assert float(last["time"]) == 2.0
    assert float(last["x"]) == pytest.approx(1 - math.exp(-2.0), rel=1e-9)  # x' = -x + 1


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("time,u\n0,1\n0.5,nan\n1,2\n", "in.csv:3: column 'u': row 1 at t=0.5 s is not finite, got nan"),
        ("time,u\n0,1\nnan,3\n1,2\n", "in.csv:3: column 'time': row 1 (after t=0 s): the time is not finite, got nan"),
    ],
)
def test_a_non_finite_input_row_is_named_by_its_line_index_and_time(build_fmu, tmp_path, capsys, text, message):
    inp = tmp_path / "in.csv"
    inp.write_text(text)
    argv = ["simulate", str(build_fmu("ode", 2)), "--input", str(inp), "-o", str(tmp_path / "o.csv"), "--no-progress"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.endswith(f"{message}\n") and err.count("\n") == 1, err


def test_fmi2_feedthrough_every_type(build_fmu):
    s = make_fmu("f", {"fmu": str(build_fmu("feedthrough", 2))})
    s.setup(0.0)
    try:
        s.set({"real_in": 2.5, "int_in": -7, "bool_in": True, "string_in": "héllo"})
        assert s.step(0.0, 0.1) is StepStatus.OK
        assert s.get(["real_out", "int_out", "bool_out", "string_out"]) == [2.5, -7, 1, "héllo"]
        kinds = {v.name: v.type for v in s.variables()}
        assert kinds["int_out"] == "integer" and kinds["bool_out"] == "boolean" and kinds["string_out"] == "string"
        assert s.variable("real_out").direct_feedthrough
    finally:
        s.terminate()


def test_fmi3_arrays_and_a_structural_parameter(build_fmu):
    s = make_fmu("f", {"fmu": str(build_fmu("feedthrough", 3)), "start": {"n": 5}})
    assert s.variable("vec_in").shape == (5,) and s.variable("mat_out").shape == (6,)
    s.setup(0.0)
    try:
        vec = np.array([1.0, -2.0, 3.0, 4.5, 5.0])
        s.set({"vec_in": vec, "real_in": 2.0, "int64_in": 2**40, "uint8_in": 200, "float32_in": 0.5, "bool_in": True})
        s.step(0.0, 0.1)
        out = s.get(["vec_out", "mat_out", "int64_out", "uint8_out", "float32_out", "bool_out"])
        np.testing.assert_array_equal(out[0], vec)
        np.testing.assert_array_equal(out[1], [2.0, 3.0, 4.0, 4.0, 5.0, 6.0])  # real_in*(i+1)+j, row major
        assert out[2:] == [2**40, 200, 0.5, True]
    finally:
        s.terminate()


@pytest.mark.parametrize("fmi", [2, 3])
def test_fmu_state_round_trip(build_fmu, fmi):
    s = make_fmu("d", {"fmu": str(build_fmu("discard", fmi))})
    s.setup(0.0)
    try:
        assert s.can_get_state
        for k in range(3):
            s.step(k * 0.01, 0.01)
        state = s.get_state()
        s.step(0.03, 0.01)
        ahead = s.get(["x"])
        s.set_state(state)
        assert s.get(["x"]) == pytest.approx([0.03])
        s.step(0.03, 0.01)
        assert s.get(["x"]) == ahead
    finally:
        s.terminate()


def scenario(tmp_path, text, name="s.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


@pytest.mark.parametrize("fmi", [2, 3])
def test_discarded_steps_are_rolled_back_and_equal_a_run_at_the_small_step(build_fmu, tmp_path, fmi):
    fmu = build_fmu("discard", fmi)
    base = f"""\
        name: rejection
        step: {{step}}
        stop: {{{{time: 1.0}}}}
        components:
          d: {{{{type: fmu, parameters: {{{{fmu: {fmu}, start: {{{{h_max: 0.025}}}}}}}}}}}}
          src: {{{{type: schedule, parameters: {{{{interpolation: linear, time: [0, 1], signals: {{{{u: [1.0, 3.0]}}}}}}}}}}}}
        connections: [d.u <- src.u]
        record: [d.x]
        """
    fine = scenario(tmp_path, base.format(step=0.025), "fine.yaml")
    coarse = scenario(tmp_path, base.format(step=0.1) + "step_rejection: {min_step: 0.001}\n", "coarse.yaml")
    assert main(["run", str(fine), "-o", str(tmp_path / "f"), "--no-progress"]) == 0
    assert main(["run", str(coarse), "-o", str(tmp_path / "c"), "--no-progress"]) == 0
    xf = {round(float(r["time"]), 9): float(r["d.x"]) for r in rows(tmp_path / "f" / "signals.csv")}
    xc = {round(float(r["time"]), 9): float(r["d.x"]) for r in rows(tmp_path / "c" / "signals.csv")}
    assert set(xc) <= set(xf) and len(xc) == 11
    for t, x in xc.items():
        assert x == pytest.approx(xf[t], rel=0, abs=1e-12), t
    # without rollback the discard is an error that says what to do
    plain = scenario(tmp_path, base.format(step=0.1), "plain.yaml")
    assert main(["run", str(plain), "-o", str(tmp_path / "p"), "--no-progress"]) == 2


@pytest.mark.parametrize("fmi", [2, 3])
def test_an_fmu_algebraic_loop_is_iterated(build_fmu, tmp_path, fmi, capsys):
    text = f"""\
        name: loop
        step: 0.1
        stop: {{steps: 5}}
        components:
          a: {{type: fmu, parameters: {{fmu: {build_fmu("loop_a", fmi)}}}}}
          b: {{type: fmu, parameters: {{fmu: {build_fmu("loop_b", fmi)}}}}}
        connections: [a.u <- b.y, b.u <- a.y]
        algebraic_loops: {{iterate: true, tolerance: 1e-12}}
        """
    path = scenario(tmp_path, text)
    assert main(["validate", str(path)]) == 0
    assert "algebraic loop" in capsys.readouterr().out
    assert main(["run", str(path), "-o", str(tmp_path / "o"), "--no-progress"]) == 0
    last = rows(tmp_path / "o" / "signals.csv")[-1]
    assert float(last["a.y"]) == pytest.approx(2.0, abs=1e-10)  # c / (1 - g)


@pytest.mark.parametrize("kind", ["gauss-seidel", "jacobi"])
def test_two_fmus_connected_under_each_algorithm(build_fmu, tmp_path, kind):
    # ode1 (u = 0) decays; ode2 integrates x' = -x + x1.  Gauss-Seidel feeds the end-of-step value.
    text = f"""\
        name: chain
        step: 0.01
        stop: {{time: 1.0}}
        algorithm: {kind}
        components:
          one: {{type: fmu, parameters: {{fmu: {build_fmu("ode", 2)}}}}}
          two: {{type: fmu, parameters: {{fmu: {build_fmu("ode", 3)}, start: {{x0: 0.0}}}}}}
        connections: [two.u <- one.y]
        record: [one.x, two.x]
        """
    assert main(["run", str(scenario(tmp_path, text)), "-o", str(tmp_path / "o"), "--no-progress"]) == 0
    last = rows(tmp_path / "o" / "signals.csv")[-1]
    assert float(last["one.x"]) == pytest.approx(math.exp(-1.0), rel=1e-12)
    # exact: x2 = t e^{-t}; the held input costs O(h)
    assert float(last["two.x"]) == pytest.approx(math.exp(-1.0), rel=0.02)


BAD = {
    "not a zip": (("ode", "not_a_zip"), "not an FMU (not a zip file)"),
    "no model description": (("ode", "no_model_description"), "no modelDescription.xml"),
    "no binary": (("ode", "no_binary"), "no binary for this platform"),
    "fmi 1.0": (("ode", "fmi1"), "FMI version 1.0 is not supported"),
    "guid mismatch": (("ode", "guid_mismatch"), "failed to instantiate (the FMU says:"),
    "fails to instantiate": (("ode", "fail_instantiate"), "failed to instantiate (the FMU says:"),
    "garbage binary": (("ode", "garbage_binary"), "cannot load its binary: binaries/"),
    "binary not named after the model identifier": (
        ("ode", "wrong_identifier"),
        "is ode_renamed.so, but the model identifier in modelDescription.xml is 'ode' (the binary must be named ode.so)",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
@pytest.mark.parametrize("fmi", [2, 3])
def test_bad_fmus_give_one_line_naming_the_fmu_and_exit_2(build_fmu, tmp_path, capsys, case, fmi):
    (name, variant), message = BAD[case]
    path = build_fmu(name, fmi, variant)
    assert main(["simulate", str(path), "-o", str(tmp_path / "o.csv"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"FMU {path}" in err and message in err


@pytest.mark.parametrize("args", [["--stop-time", "inf"], ["--step-size", "1e-300"]])
def test_simulate_refuses_more_steps_than_a_run_takes(build_fmu, tmp_path, capsys, args):
    assert main(["simulate", str(build_fmu("ode", 2)), "-o", str(tmp_path / "o.csv"), *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "is more than 2147483647 steps, the most a run takes" in err


def test_guid_mismatch_says_so(build_fmu, tmp_path, capsys):
    main(["simulate", str(build_fmu("ode", 2, "guid_mismatch")), "-o", str(tmp_path / "o.csv")])
    assert "guid" in capsys.readouterr().err.lower()


@pytest.mark.parametrize("fmi", [2, 3])
def test_guid_mismatch_is_one_line_from_the_console(build_fmu, tmp_path, fmi):
    """The FMU's own error is quoted in the line, not printed a second time by Python's logging (a
    subprocess: pytest's log capture would hide that second line)."""
    path = build_fmu("ode", fmi, "guid_mismatch")
    proc = subprocess.run(
        [sys.executable, "-m", "astrobaby", "simulate", str(path), "-o", str(tmp_path / "o.csv"), "--no-progress"],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1, proc.stderr
    assert proc.stderr.startswith(f"astrobaby: error: FMU {path}: failed to instantiate (the FMU says: Wrong GUID")


@pytest.mark.parametrize("fmi", [2, 3])
def test_a_binary_that_cannot_be_loaded_leaves_the_working_directory(build_fmu, tmp_path, monkeypatch, fmi):
    """fmpy changes into the binary's folder to load it and stays there when the load fails."""
    monkeypatch.chdir(tmp_path)
    slave = make_fmu("m", {"fmu": str(build_fmu("ode", fmi, "garbage_binary"))})
    with pytest.raises(FmuError, match=r"cannot load its binary: binaries/[\w-]+/ode\.so: invalid ELF header$"):
        slave.setup(0.0)
    slave.terminate()
    assert Path.cwd() == tmp_path


@pytest.mark.parametrize("fmi", [2, 3])
def test_a_run_into_a_relative_folder_with_an_unloadable_fmu_is_one_line(build_fmu, tmp_path, monkeypatch, capsys, fmi):
    """The default results folder, runs/<name>, is relative: the run resolves it at its start, and the
    failed load leaves the working directory alone, so the summary is written and the error is one line."""
    monkeypatch.chdir(tmp_path)
    path = scenario(
        tmp_path,
        f"""\
        name: sc_garbage_binary
        step: 0.1
        stop: {{steps: 5}}
        components:
          m: {{type: fmu, parameters: {{fmu: {build_fmu("ode", fmi, "garbage_binary")}}}}}
        """,
    )
    assert main(["run", str(path), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "cannot load its binary" in err and "invalid ELF header" in err, err
    assert Path.cwd() == tmp_path
    summary = json.loads((tmp_path / "runs" / "sc_garbage_binary" / "summary.json").read_text())
    assert summary["status"] == "error" and "cannot load its binary" in summary["error"]


def test_a_variable_that_does_not_exist(build_fmu, tmp_path, capsys):
    assert main(["simulate", str(build_fmu("ode", 2)), "-o", str(tmp_path / "o.csv"), "--start", "xo=1"]) == 2
    err = capsys.readouterr().err
    assert "has no variable 'xo' (did you mean" in err and "'x0'" in err


def test_a_start_value_of_the_wrong_type(build_fmu, tmp_path, capsys):
    assert main(["simulate", str(build_fmu("ode", 3)), "-o", str(tmp_path / "o.csv"), "--start", "a=fast"]) == 2
    err = capsys.readouterr().err
    assert "start value of a must be a Real (Float64), got 'fast'" in err and "FMU " in err


def feedthrough_with_start(build_fmu, tmp_path, fmi: int, start: str) -> Path:
    """A scenario of the feedthrough test FMU (FMI ``fmi``) with ``start`` (YAML) on line 9."""
    text = f"""\
        name: bad
        step: 0.1
        stop: {{steps: 1}}
        components:
          m:
            type: fmu
            parameters:
              fmu: {build_fmu("feedthrough", fmi)}
              start: {start}
        """
    return scenario(tmp_path, text)


def test_a_start_value_of_the_wrong_type_in_a_scenario_names_file_and_line(build_fmu, tmp_path, capsys):
    assert main(["validate", str(feedthrough_with_start(build_fmu, tmp_path, 2, "{int_in: 2.5}"))]) == 2
    err = capsys.readouterr().err
    assert ":9: components.m.parameters.start.int_in: FMU " in err and "must be an Integer" in err


@pytest.mark.parametrize("fmi, value", [(2, 2**31), (2, -(2**31) - 1), (3, 2**31)])
def test_an_integer_start_value_beyond_its_type_is_refused_at_validate(build_fmu, tmp_path, capsys, fmi, value):
    """Before a run: an Int32 that does not fit would overflow when set (issue 16, point 3)."""
    assert main(["validate", str(feedthrough_with_start(build_fmu, tmp_path, fmi, f"{{int_in: {value}}}"))]) == 2
    err = capsys.readouterr().err
    kind = "Integer" if fmi == 2 else "Int32"
    assert ":9: components.m.parameters.start.int_in: FMU " in err, err
    assert f"must be in -2147483648..2147483647 ({kind}), got {value}" in err


def test_relative_fmu_paths_resolve_against_the_scenario(build_fmu, tmp_path):
    fmu = build_fmu("ode", 2)
    (tmp_path / "sub").mkdir()
    target = tmp_path / "sub" / "model.fmu"
    target.write_bytes(fmu.read_bytes())
    path = scenario(
        tmp_path,
        "name: rel\nstep: 0.1\nstop: {steps: 2}\ncomponents:\n  m: {type: fmu, parameters: {fmu: sub/model.fmu}}\n",
    )
    assert main(["validate", str(path)]) == 0


def test_fmu_log_messages_go_to_python_logging(build_fmu, caplog):
    with pytest.raises(FmuError):
        s = make_fmu("m", {"fmu": str(build_fmu("ode", 2, "fail_instantiate")), "logging": True})
        s.setup(0.0)
    assert any(r.name == "astrobaby.fmu.m" for r in caplog.records)


def test_unknown_parameter_of_the_fmu_type():
    with pytest.raises(ParameterError) as info:
        make_fmu("m", {"fmu": "x.fmu", "stat": {}})
    assert info.value.path == ("stat",)


@pytest.mark.parametrize("fmi", [2, 3])
def test_simulate_and_compare_against_analytic_references(build_fmu, tmp_path, fmi):
    t = np.linspace(0.0, 3.0, 61)
    good, bad = tmp_path / "ref.csv", tmp_path / "wrong.csv"
    good.write_text("time,x\n" + "".join(f"{float(a)!r},{math.exp(-a)!r}\n" for a in t))
    bad.write_text("time,x\n" + "".join(f"{float(a)!r},{math.exp(-0.7 * a)!r}\n" for a in t))
    out = tmp_path / "out.csv"
    assert (
        main(
            [
                "simulate",
                str(build_fmu("ode", fmi)),
                "-o",
                str(out),
                "--no-progress",
                "--output",
                "x",
                "--output-interval",
                "0.2",
            ]
        )
        == 0
    )
    assert len(rows(out)) == 16
    assert main(["compare", str(out), str(good)]) == 0
    assert main(["compare", str(out), str(bad)]) == 1
    # the Euler integrator of "discard" against x = u t, u = 1
    ref = tmp_path / "ramp.csv"
    ref.write_text("time,x\n0,0\n1,1\n")
    assert main(["simulate", str(build_fmu("discard", fmi)), "-o", str(out), "--no-progress"]) == 0
    assert main(["compare", str(out), str(ref)]) == 0


def test_an_unsupported_fmu_kind_is_one_line(build_fmu, tmp_path, capsys):
    import zipfile

    src = build_fmu("ode", 3)
    dst = tmp_path / "scheduled.fmu"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item)
            if item.filename == "modelDescription.xml":
                data = data.replace(b"<CoSimulation", b"<ScheduledExecution")
            zout.writestr(item, data)
    assert main(["simulate", str(dst), "-o", str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err
    assert f"FMU {dst}: unsupported FMU kind: it offers scheduled execution" in err and err.count("\n") == 1


def test_fmi2_scalars_from_index_0_of_one_kind_are_one_vector():
    from types import SimpleNamespace as V

    from astrobaby.cosim.fmu import scalar_vectors

    def var(name, causality="output", type_="Real"):
        return name, V(name=name, causality=causality, type=type_, variability="continuous")

    variables = dict(
        [
            var("x[0]"),
            var("x[1]"),
            var("x[2]"),  # a vector x of 3
            var("y[1]"),
            var("y[2]"),  # 1-based (Modelica): scalars
            var("z[0]"),
            var("z[2]"),  # a gap: scalars
            var("u[0]", "input"),
            var("u[1]"),  # mixed causality: scalars
            var("w"),
            var("w[0]"),  # w itself exists: scalars
            var("der(x[0])"),
            var("A[0,1]"),
        ]
    )
    found = scalar_vectors(variables)
    assert list(found) == ["x"] and [v.name for v in found["x"]] == ["x[0]", "x[1]", "x[2]"]


@pytest.mark.parametrize("vectors", [True, False])
def test_fmi2_vectors_can_be_kept_as_scalars(thruster_root, vectors):
    fmu = thruster_root / "fmus" / "build" / "AstroBabyThruster-fmi2.fmu"
    names = {v.name for v in make_fmu("m", {"fmu": str(fmu), "vectors": vectors}).variables()}
    assert ("thrust" in names) == vectors and ("thrust[3]" in names) != vectors
