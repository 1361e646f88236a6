"""Tests of cosim.compare: the FMI Cross-Check band rule, the CSV reader, the CLI entry."""

from __future__ import annotations

import argparse
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from astrobaby.cosim.commands import add_commands
from astrobaby.cosim.compare import band_check, cmd_compare, compare, read_signals
from astrobaby.cosim.errors import ScenarioError

T = np.linspace(0.0, 10.0, 201)


def sine(t):
    return np.sin(2 * np.pi * t / 5.0)  # range 2, two periods over [0, 10] s


def write(path, columns, quote=True):
    """Write ``{name: values}`` (``time`` first) as a cross-check CSV; return the path."""
    names = list(columns)
    q = (lambda n: f'"{n}"') if quote else (lambda n: n)
    rows = [",".join(q(n) for n in names)]
    rows += [",".join(repr(float(v)) for v in vals) for vals in zip(*columns.values())]
    path.write_text("\n".join(rows) + "\n")
    return path


def pair(tmp_path, y_res, y_ref=None, t_res=T, t_ref=T, name="x"):
    ref = write(tmp_path / "ref.csv", {"time": t_ref, name: sine(t_ref) if y_ref is None else y_ref})
    res = write(tmp_path / "res.csv", {"time": t_res, name: y_res})
    return res, ref


# --- band_check, directly --------------------------------------------------------------------------


def test_identical_signal_passes_with_every_sample_inside():
    check = band_check(T, sine(T), T, sine(T))
    assert check.passed and check.fraction_inside == 1.0 and check.n_samples == len(T)
    assert check.max_deviation == 0.0
    assert check.epsilon == pytest.approx(0.2, rel=1e-4)  # 10 % of the range 2


@pytest.mark.parametrize("shift, passed", [(0.05, True), (0.09, True), (0.20, False)])
def test_offset_as_fraction_of_range(shift, passed):
    check = band_check(T, sine(T) + 2.0 * shift, T, sine(T))
    assert check.passed is passed
    if not passed:
        assert check.fraction_inside == 0.0
        assert check.max_deviation == pytest.approx(2.0 * shift - check.epsilon, abs=1e-3)  # in units


@pytest.mark.parametrize("share, passed", [(0.05, True), (0.10, True), (0.15, False)])
def test_at_least_90_percent_of_samples_inside(share, passed):
    t = np.linspace(0.0, 10.0, 200)
    y = sine(t)
    bad = np.random.default_rng(1).choice(len(t), size=int(share * len(t)), replace=False)
    y[bad] += 3.0
    check = band_check(t, y, T, sine(T))
    assert check.n_outside == len(bad)
    assert check.fraction_inside == pytest.approx(1.0 - share)
    assert check.passed is passed


@pytest.mark.parametrize("offset, passed", [(0.4, True), (-0.49, True), (0.6, False), (-0.6, False)])
def test_constantly_zero_reference_uses_absolute_half_unit(offset, passed):
    check = band_check(T, np.full_like(T, offset), T, np.zeros_like(T))
    assert check.epsilon == 0.5
    assert check.passed is passed


@pytest.mark.parametrize("value, passed", [(5.4, True), (5.6, False)])
def test_constant_nonzero_reference_uses_ten_percent_of_its_value_like_fmpy(value, passed):
    check = band_check(T, np.full_like(T, value), T, np.full_like(T, 5.0))
    assert check.epsilon == pytest.approx(0.5)
    assert check.passed is passed


@pytest.mark.parametrize("n", [11, 57, 2001])
def test_result_on_another_time_grid_passes(n):
    t = np.linspace(0.0, 10.0, n)
    check = band_check(t, sine(t), T, sine(T))
    assert check.passed and check.fraction_inside == 1.0


def step_reference():
    """0 until 5 s, then 1, with the event as a repeated time row (as in cross-check files)."""
    t = np.concatenate([np.linspace(0, 5, 11), np.linspace(5, 10, 11)])
    return t, (t > 5).astype(float) + np.r_[np.zeros(11), np.ones(11)] * (t == 5)


def test_step_with_samples_right_at_the_event_passes():
    t_ref, y_ref = step_reference()
    assert list(y_ref[10:12]) == [0.0, 1.0] and t_ref[10] == t_ref[11] == 5.0
    t = np.r_[np.linspace(0, 5, 101), np.linspace(5, 10, 101)]  # another grid, both values at 5 s
    y = np.r_[np.zeros(101), np.ones(101)]
    check = band_check(t, y, t_ref, y_ref)
    assert check.passed and check.fraction_inside == 1.0
    # without the min/max window (dx=1) the pre-event value at 5 s lies outside the band
    narrow = band_check(t, y, t_ref, y_ref, dx=1)
    assert narrow.n_outside >= 1


def test_step_within_horizontal_tolerance_passes_and_beyond_it_fails():
    t_ref, y_ref = step_reference()
    t = np.linspace(0, 10, 1001)
    assert band_check(t, (t >= 5.05).astype(float), t_ref, y_ref).fraction_inside == 1.0  # 0.5 % late
    late = band_check(t, (t >= 6.5).astype(float), t_ref, y_ref)  # 15 % late
    assert not late.passed and late.max_deviation == pytest.approx(0.9)


def test_samples_outside_the_reference_span_are_not_judged():
    t = np.linspace(-5.0, 15.0, 401)
    y = np.where((t >= 0) & (t <= 10), sine(t), 100.0)
    check = band_check(t, y, T, sine(T))
    assert check.n_samples == 201 and check.passed and check.fraction_inside == 1.0
    assert not band_check(t[t > 10], y[t > 10], T, sine(T)).passed  # nothing to judge


def test_non_finite_result_values_count_as_outside():
    y = sine(T)
    y[:30] = np.nan
    check = band_check(T, y, T, sine(T))
    assert check.n_outside == 30 and not check.passed and check.max_deviation == np.inf


def test_bad_tolerances_are_rejected():
    with pytest.raises(ValueError, match="required"):
        band_check(T, sine(T), T, sine(T), required=0.0)
    with pytest.raises(ValueError, match="equal length"):
        band_check(T, sine(T)[:-1], T, sine(T))


# --- agreement with FMPy ---------------------------------------------------------------------------


def fmpy_outliers(t, y, t_ref, y_ref):
    from fmpy.cross_check import validate_signal

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # it imports scipy.ndimage.filters
        return validate_signal(t=t, y=y, t_ref=t_ref, y_ref=y_ref, t_start=t_ref[0], t_stop=t_ref[-1])


@pytest.mark.parametrize("noise", [0.15, 0.3])
def test_band_and_outliers_agree_with_fmpy_cross_check(noise):
    rng = np.random.default_rng(7)
    t = np.sort(rng.uniform(0.0, 10.0, 500))
    y = sine(t) + rng.normal(0.0, noise, len(t))
    t_band, y_min, y_max, i_out = fmpy_outliers(t, y, T, sine(T))
    check = band_check(t, y, T, sine(T))
    assert_allclose(check.t_band, t_band)
    assert_allclose(check.y_min, y_min, atol=1e-12)
    assert_allclose(check.y_max, y_max, atol=1e-12)
    assert 0 < check.n_outside == int(np.sum(i_out))
    assert check.passed == bool(np.sum(i_out) / len(i_out) <= 0.1) == (noise < 0.2)


def test_step_band_agrees_with_fmpy_util_which_also_treats_repeated_times_as_a_jump():
    from fmpy.util import validate_signal

    t_ref, y_ref = step_reference()
    t = np.linspace(0, 10, 301)
    y = (t >= 5.02).astype(float)
    _, y_min, y_max, i_out = validate_signal(t, y, t_ref.copy(), y_ref, dx=21)
    check = band_check(t, y, t_ref, y_ref)
    assert_allclose(check.y_min, y_min, atol=1e-9)
    assert_allclose(check.y_max, y_max, atol=1e-9)
    assert check.n_outside == int(np.sum(i_out)) == 0


def test_reader_agrees_with_fmpy_read_csv(tmp_path):
    from fmpy.util import read_csv

    path = write(tmp_path / "r.csv", {"time": T, "a.b[2]": sine(T), "der(x)": np.cos(T)})
    ours, theirs = read_signals(path), read_csv(path)
    assert list(ours) == list(theirs.dtype.names) == ["time", "a.b[2]", "der(x)"]
    for name in ours:
        assert_array_equal(ours[name], theirs[name])


# --- compare and the files -------------------------------------------------------------------------


def test_identical_files_pass(tmp_path):
    res, ref = pair(tmp_path, sine(T))
    comparison = compare(res, ref)
    assert comparison.passed
    assert [(s.name, s.passed, s.n_samples, s.reason) for s in comparison.signals] == [("x", True, 201, "")]


def test_exact_names_quoted_or_not_with_commas_and_extra_result_signals_ignored(tmp_path):
    names = ["body.r[1]", "der(v)", "m[1,2]"]
    ref = write(tmp_path / "ref.csv", {"time": T, **{n: sine(T) for n in names}})
    res = write(tmp_path / "res.csv", {"time": T, "extra": T, **{n: sine(T) for n in names}})
    comparison = compare(res, ref)
    assert [s.name for s in comparison.signals] == names and comparison.passed
    plain = write(tmp_path / "plain.csv", {"time": T, "body.r[1]": sine(T)}, quote=False)
    assert compare(plain, ref, names=["body.r[1]"]).passed


def test_file_level_shift_and_corruption(tmp_path):
    assert compare(*pair(tmp_path, sine(T) + 0.1)).passed  # 5 % of the range
    assert not compare(*pair(tmp_path, sine(T) + 0.4)).passed  # 20 %
    y = sine(T)
    y[::7] += 5.0  # 29 of 201 samples (14 %)
    assert not compare(*pair(tmp_path, y)).passed


def test_missing_signal_fails_with_a_reason_naming_it(tmp_path):
    ref = write(tmp_path / "ref.csv", {"time": T, "x": sine(T), "omega": np.cos(T)})
    res = write(tmp_path / "res.csv", {"time": T, "x": sine(T)})
    comparison = compare(res, ref)
    assert not comparison.passed
    missing = comparison.signals[1]
    assert (missing.name, missing.passed, missing.reason) == ("omega", False, "missing from the result")
    assert "omega" in comparison.table() and "missing from the result" in comparison.table()


def test_names_select_signals(tmp_path):
    ref = write(tmp_path / "ref.csv", {"time": T, "x": sine(T), "y": np.cos(T)})
    res = write(tmp_path / "res.csv", {"time": T, "x": sine(T), "y": np.cos(T) + 9})
    assert compare(res, ref, names=["x"]).passed
    assert not compare(res, ref).passed
    with pytest.raises(ScenarioError, match=r"ref\.csv: no signal 'z'"):
        compare(res, ref, names=["z"])


def test_table_is_fixed_width_with_a_final_line(tmp_path):
    ref = write(tmp_path / "ref.csv", {"time": T, "x": sine(T), "a.long.name": sine(T)})
    res = write(tmp_path / "res.csv", {"time": T, "x": sine(T), "a.long.name": sine(T) + 1})
    lines = compare(res, ref).table().splitlines()
    assert lines[0].split() == ["signal", "samples", "%", "inside", "max", "excess", "result"]
    assert lines[1].split()[:4] == ["x", "201", "100.0", "0"] and lines[1].endswith("PASS")
    assert lines[2].split()[:3] == ["a.long.name", "201", "0.0"] and "FAIL" in lines[2]
    assert lines[1].index("201") == lines[2].index("201")
    assert lines[-1].startswith("FAIL: 1 of 2 signals") and "a.long.name" in lines[-1]


# --- bad files: one test per case, each naming the file ----------------------------------------------


def test_missing_file(tmp_path):
    _, ref = pair(tmp_path, sine(T))
    with pytest.raises(ScenarioError, match=r"nothere\.csv: cannot read"):
        compare(tmp_path / "nothere.csv", ref)


def test_first_column_not_time(tmp_path):
    res, _ = pair(tmp_path, sine(T))
    bad = write(tmp_path / "bad.csv", {"t": T, "x": sine(T)})
    with pytest.raises(ScenarioError, match=r"bad\.csv: not a CSV with a 'time' first column"):
        compare(res, bad)


def test_empty_file(tmp_path):
    _, ref = pair(tmp_path, sine(T))
    (tmp_path / "empty.csv").write_text("")
    with pytest.raises(ScenarioError, match=r"empty\.csv: not a CSV with a 'time'"):
        compare(tmp_path / "empty.csv", ref)


def test_non_numeric_value(tmp_path):
    _, ref = pair(tmp_path, sine(T))
    (tmp_path / "res.csv").write_text('"time","x"\n0,1\n0.1,abc\n')
    with pytest.raises(ScenarioError, match=r"res\.csv:3: column 'x': not a number: 'abc'"):
        compare(tmp_path / "res.csv", ref)


def test_row_of_wrong_length(tmp_path):
    _, ref = pair(tmp_path, sine(T))
    (tmp_path / "res.csv").write_text("time,x\n0,1\n0.1\n")
    with pytest.raises(ScenarioError, match=r"res\.csv:3: expected 2 values, got 1"):
        compare(tmp_path / "res.csv", ref)


def test_time_decreasing(tmp_path):
    res, _ = pair(tmp_path, sine(T))
    (tmp_path / "ref.csv").write_text("time,x\n0,1\n0.2,1\n0.2,2\n0.1,2\n")
    with pytest.raises(ScenarioError, match=r"ref\.csv:5: time 0.1 s is before the previous 0.2 s"):
        compare(res, tmp_path / "ref.csv")


def test_no_common_signals(tmp_path):
    ref = write(tmp_path / "ref.csv", {"time": T, "x": sine(T)})
    res = write(tmp_path / "res.csv", {"time": T, "y": sine(T)})
    with pytest.raises(ScenarioError, match=r"res\.csv: none of the signals of .*ref\.csv"):
        compare(res, ref)


def test_non_finite_reference_value(tmp_path):
    y = sine(T)
    y[3] = np.nan
    res, ref = pair(tmp_path, sine(T), y_ref=y)
    with pytest.raises(ScenarioError, match=r"ref\.csv: column 'x': value is not finite"):
        compare(res, ref)


# --- the CLI entry ---------------------------------------------------------------------------------


def parse(argv):
    parser = argparse.ArgumentParser(prog="astrobaby")
    add_commands(parser.add_subparsers(dest="command", required=True))
    return parser.parse_args(argv)


def test_cmd_compare_returns_0_on_pass_and_prints_the_table(tmp_path, capsys):
    res, ref = pair(tmp_path, sine(T))
    args = parse(["compare", str(res), str(ref)])
    assert args.func.__name__ == "astrobaby.cosim.compare.cmd_compare" and args.names is None
    assert args.func(args) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0].startswith("signal") and "PASS: 1 of 1" in out


def test_cmd_compare_returns_1_on_fail(tmp_path, capsys):
    ref = write(tmp_path / "ref.csv", {"time": T, "x": sine(T), "y": sine(T)})
    res = write(tmp_path / "res.csv", {"time": T, "x": sine(T) + 1, "y": sine(T)})
    args = parse(["compare", str(res), str(ref), "--names", "x", "y"])
    assert args.names == ["x", "y"]
    assert cmd_compare(args) == 1
    assert "FAIL: 1 of 2" in capsys.readouterr().out
    assert cmd_compare(parse(["compare", str(res), str(ref), "--names", "y"])) == 0
