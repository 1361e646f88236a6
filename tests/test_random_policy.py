"""The ``random-policy`` component type: the learner's bootstrap alone, as a baseline of its own."""

from pathlib import Path

import pytest
from policies import random_policy, with_learner

from astrobaby.cosim.cli import main
from astrobaby.cosim.scenario import scenario_from_text

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.parametrize(("scenario", "steps"), [("beacon_planar.yaml", 4000), ("beacon.yaml", 2000)])
def test_the_random_policy_gives_what_a_learner_that_never_ends_its_calibration_gives(tmp_path, scenario, steps):
    """Same name, parameters and seed: the episodes are byte-identical to the learner's with
    ``perception: {calibration_steps: 1000000000}`` (which only ever gives the bootstrap's random signal)."""
    text = (ROOT / "scenarios" / scenario).read_text()
    calibrating = tmp_path / "calibrating.yaml"
    calibrating.write_text(with_learner(text, "perception: {calibration_steps: 1000000000}"))
    policy = tmp_path / "random.yaml"
    policy.write_text(random_policy(text))
    for path in (calibrating, policy):
        assert main(["run", str(path), "-o", str(tmp_path / path.stem), "--steps", str(steps), "--no-progress"]) == 0
    ours = (tmp_path / "random" / "episodes.csv").read_bytes()
    assert ours.count(b"\n") > 3  # several episodes
    assert ours == (tmp_path / "calibrating" / "episodes.csv").read_bytes()
    assert not (tmp_path / "random" / "kb.sqlite").exists()  # it learns nothing and keeps nothing


def test_the_random_policy_validates_the_learners_parameters():
    text = random_policy((ROOT / "scenarios" / "beacon_planar.yaml").read_text())
    scenario_from_text(text).build()  # every connection of the learner resolves
    bad = with_learner(text, "bootstrap: {hold: 0}")
    with pytest.raises(ValueError, match=r"bootstrap.hold: Input should be greater than 0"):
        scenario_from_text(bad, "x.yaml").build()
