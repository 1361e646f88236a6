"""The scenarios shipped in scenarios/: each validates; the open-loop ones match analytic values."""

import csv
from pathlib import Path

import pytest

from cosim.cli import main

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"


def last_row(path: Path) -> dict[str, float]:
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: float(v) for k, v in rows[-1].items()}


@pytest.mark.parametrize("scenario", sorted(p.name for p in SCENARIOS.glob("*.yaml")))
def test_every_shipped_scenario_validates(scenario, capsys, thruster_root):
    path = SCENARIOS / scenario
    if "AstroBabyThruster" in path.read_text():      # the C plant FMU: validate next to a build of it
        path = thruster_root / "scenarios" / scenario
    assert main(["validate", str(path)]) == 0
    assert ": ok (" in capsys.readouterr().out


def test_open_loop_slew_turns_by_half_alpha_t_squared(tmp_path):
    assert main(["run", str(SCENARIOS / "open_loop_slew.yaml"), "-o", str(tmp_path), "--no-progress"]) == 0
    row = last_row(tmp_path / "signals.csv")
    assert row["time"] == pytest.approx(2.0, abs=1e-12)
    expected = 0.5 * (0.2 / 2.5) * 2.0**2            # tau = 0.2 N m, Izz = 2.5 kg m^2
    assert abs(row["robot.rotation[2]"] / expected - 1) < 1e-6
    assert row["robot.rotation[0]"] == 0.0 and row["robot.rotation[1]"] == 0.0


def test_open_loop_translate_moves_by_half_a_t_squared(tmp_path):
    assert main(["run", str(SCENARIOS / "open_loop_translate.yaml"), "-o", str(tmp_path), "--no-progress"]) == 0
    row = last_row(tmp_path / "signals.csv")
    expected = 0.5 * (2.0 / 10.0) * 5.0**2           # F = 2 N, m = 10 kg
    assert abs(row["robot.position[0]"] / expected - 1) < 1e-6
    assert row["robot.distance"] == pytest.approx(20.0 - expected, rel=1e-9)
