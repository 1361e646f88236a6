"""astrobaby.gym: every registered id through Gymnasium's checker; the reach criterion against the plant's
own signal and against what ``astrobaby run`` writes in episodes.csv for the same seed and actions;
seeding and determinism; command levels; vector environments in two processes; bad input."""

from __future__ import annotations

import csv
import importlib.util
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium
import numpy as np
import pytest
import yaml
from gymnasium.utils.env_checker import check_env

import astrobaby.gym
from astrobaby.cosim.errors import ScenarioError
from astrobaby.cosim.run import run_scenario
from astrobaby.cosim.scenario import scenario_from_text
from astrobaby.cosim.testing import check_slave
from astrobaby.cosim.variables import parse_ref
from astrobaby.cosim.yamlsrc import load
from astrobaby.gym import ENVIRONMENTS, ScenarioEnv
from astrobaby.gym.external import external_input

ROOT = Path(__file__).resolve().parents[1]
FMU_ID = "astrobaby/ThrusterFMU-v0"
#: what Gymnasium's checker may say of our spaces: the observation is unbounded, the oscillator's force is +-2 N
EXPECTED = ("observation space minimum value is -infinity", "observation space maximum value is infinity")
UNNORMALIZED = "we recommend using a symmetric and normalized space"


@pytest.fixture(scope="module")
def thruster_scenario(tmp_path_factory) -> Path:
    """scenarios/thruster_fmu2.yaml next to ../fmus/build/ holding its C plant FMU, built here (FMI 2.0)."""
    spec = importlib.util.spec_from_file_location("thruster_build", ROOT / "fmus" / "thruster" / "build.py")
    builder = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = builder
    spec.loader.exec_module(builder)
    root = tmp_path_factory.mktemp("gym_thruster")
    (root / "scenarios").mkdir()
    shutil.copy(ROOT / "scenarios" / "thruster_fmu2.yaml", root / "scenarios")
    builder.build(2, root / "fmus" / "build")
    return root / "scenarios" / "thruster_fmu2.yaml"


def scenario_file(env_id: str, request) -> Path:
    if env_id == FMU_ID:
        return request.getfixturevalue("thruster_scenario")
    return ROOT / "scenarios" / ENVIRONMENTS[env_id]


def make(env_id: str, request, **options) -> gymnasium.Env:
    if env_id == FMU_ID:
        options["scenario"] = request.getfixturevalue("thruster_scenario")
    return gymnasium.make(env_id, **options)


@pytest.mark.parametrize("env_id", list(ENVIRONMENTS))
def test_every_registered_id_passes_gymnasium_s_checker(env_id, request):
    env = make(env_id, request, render_mode="rgb_array")
    try:
        with warnings.catch_warnings(record=True) as said:
            warnings.simplefilter("always")
            check_env(env.unwrapped)
    finally:
        env.close()
    allowed = EXPECTED + ((UNNORMALIZED,) if env_id == "astrobaby/Oscillator-v0" else ())
    others = [str(w.message) for w in said if not any(a in str(w.message) for a in allowed)]
    assert not others, others


# -- the reach criterion --------------------------------------------------------------------------


def easy(env_id: str, request) -> dict:
    """The id's scenario with a reach random commands meet: beacons nearer and wider, a looser setpoint."""
    data, _ = load(scenario_file(env_id, request))
    ep = data["episodes"]
    if env_id == "astrobaby/Oscillator-v0":
        ep["reach"].update(radius=0.2, hold=3)
        ep["max_steps"] = 30
    else:
        ep["reset"]["beacon_position"] = {"low": [-4, -4, 0], "high": [4, 4, 0]}
        ep["reach"]["radius"] = 3.5
        ep["max_steps"] = 60
    return data


def reach_value(env: ScenarioEnv, signal: str) -> float:
    """The reach signal, read from the plant itself."""
    system = env.execution.system
    _, ref = system.resolve(parse_ref(signal))
    value = system.slaves[ref.component].get([ref.variable])[0]
    return float(value if ref.index is None else value[ref.index])


def run_random_episodes(env: ScenarioEnv, data: dict, episodes: int, seed: int) -> list[bool]:
    """``episodes`` of random actions, asserting at each step that ``terminated`` is the reach criterion."""
    reach, max_steps = data["episodes"]["reach"], env.episodes.max_steps
    target, radius, hold = reach.get("target"), reach["radius"], reach.get("hold", 1)

    def inside(v: float) -> bool:
        return (v if target is None else abs(v - target)) < radius

    env.action_space.seed(seed)
    env.reset(seed=seed)
    ends = []
    for k in range(episodes):
        values = [reach_value(env, reach["signal"])] if k == 0 else []  # a run judges its first start too
        for step in range(1, max_steps + 1):
            _, _, terminated, truncated, _ = env.step(env.action_space.sample())
            values.append(reach_value(env, reach["signal"]))
            holds = len(values) >= hold and all(inside(v) for v in values[-hold:])
            assert terminated == holds, f"episode {k}, step {step}: terminated {terminated}, criterion {holds}"
            assert truncated == (not holds and step == max_steps), f"episode {k}, step {step}"
            if terminated or truncated:
                break
        ends.append(terminated)
        env.reset()
    return ends


@pytest.mark.parametrize("env_id", list(ENVIRONMENTS))
def test_three_random_episodes_end_exactly_when_the_reach_criterion_holds(env_id, request):
    env = make(env_id, request).unwrapped
    try:
        data, _ = load(scenario_file(env_id, request))
        run_random_episodes(env, data, 3, seed=7)
    finally:
        env.close()


@pytest.mark.parametrize("env_id", ["astrobaby/BeaconPlanar-v0", "astrobaby/Oscillator-v0"])
def test_random_episodes_that_reach_terminate_there(env_id, request):
    data = easy(env_id, request)
    env = ScenarioEnv(data)
    try:
        ends = run_random_episodes(env, data, 4 if "Oscillator" in env_id else 6, seed=3)
    finally:
        env.close()
    assert any(ends) and not all(ends), ends


def toward_the_beacon(rng: np.random.Generator, random_episode: bool):
    """A policy of the plane: random commands, or a PD law on the beacon's yaw and full thrust when it is ahead."""
    last = {}

    def act(obs: np.ndarray) -> np.ndarray:
        yaw, before = float(obs[1]), last.get("yaw", float(obs[1]))
        last["yaw"] = yaw
        if random_episode:
            return rng.uniform(-1, 1, 2)
        return np.array([1.0 if abs(yaw) < 0.15 else 0.0, np.clip(2 * yaw + 20 * (yaw - before), -1, 1)])

    return act


@pytest.mark.parametrize("env_id", ["astrobaby/BeaconPlanar-v0", FMU_ID])
def test_the_episodes_end_as_astrobaby_run_writes_them_for_the_same_seed_and_actions(env_id, request, tmp_path):
    """The env's episodes against episodes.csv of ``astrobaby run`` with the env's commands played by a schedule."""
    seed, rng = 4, np.random.default_rng(0)
    env = make(env_id, request).unwrapped
    commands, ends = [], []
    try:
        obs, _ = env.reset(seed=seed)
        for k in range(6):
            policy = toward_the_beacon(rng, random_episode=k % 3 == 1)
            terminated = truncated = False
            while not (terminated or truncated):  # the env truncates at the scenario's 400 steps
                command = np.clip(policy(obs), -1, 1)
                commands.append([float(c) for c in command])
                obs, _, terminated, truncated, info = env.step(command)
            ends.append((terminated, info["steps"]))
            obs, _ = env.reset()
    finally:
        env.close()
    assert {reached for reached, _ in ends} == {True, False}, ends

    path = scenario_file(env_id, request)
    data, _ = load(path)
    plant = data["episodes"]["component"]
    if "fmu" in data["components"][plant]["parameters"]:
        data["components"][plant]["parameters"]["fmu"] = str(
            path.parent / data["components"][plant]["parameters"]["fmu"]
        )
    step = data["step"]
    data["components"]["learner"] = {  # row k is the command of step k: the schedule steps first, to t_k + dt
        "type": "schedule",
        "parameters": {"time": [(k + 0.5) * step for k in range(len(commands))], "signals": {"action": commands}},
    }
    data["connections"] = [c for c in data["connections"] if not c.startswith("learner.")]
    data["record"] = [f"{plant}.distance"]
    data["episodes"].update(notify=[], log={}, count=len(ends))
    data["stop"] = {"steps": len(commands) + 1}
    text = yaml.safe_dump(data, sort_keys=False)  # the reset ranges in their order: the order of the draws
    run_scenario(scenario_from_text(text, "replay.yaml"), tmp_path / "run", seed=seed, progress=False)
    with open(tmp_path / "run" / "episodes.csv", newline="") as f:
        written = [(r["reached"] == "1", int(r["steps"])) for r in csv.DictReader(f)]
    assert written == ends


# -- reward, seeding, actions ---------------------------------------------------------------------


def test_the_reward_is_the_decrease_of_the_goal_s_cost():
    env = gymnasium.make("astrobaby/Oscillator-v0", max_steps=20).unwrapped
    try:
        env.action_space.seed(0)
        obs, info = env.reset(seed=2)
        target = env.interface.target
        assert target == 1.0 and env.interface.goal == 2
        start = info["cost"]
        assert info["cost"] == pytest.approx(abs(obs[2] - target), abs=1e-6)
        total = 0.0
        for _ in range(20):
            before = info["cost"]
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
            assert reward == before - info["cost"]
            assert info["cost"] == pytest.approx(abs(obs[2] - target), abs=1e-6)
            total += reward
        assert truncated and info["steps"] == 20
        assert total == pytest.approx(start - info["cost"])
    finally:
        env.close()


def rollout(env: gymnasium.Env, seed: int, actions: list) -> list:
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for a in actions:
        obs, reward, terminated, truncated, _ = env.step(a)
        out.append((obs, reward, terminated, truncated))
        if terminated or truncated:
            out.append(env.reset()[0])
    return out


def first_difference(a: list, b: list) -> int | None:
    for k, (x, y) in enumerate(zip(a, b)):
        if not all(
            np.array_equal(p, q)
            for p, q in zip(x if isinstance(x, tuple) else (x,), y if isinstance(y, tuple) else (y,))
        ):
            return k
    return None


def test_the_same_seed_gives_the_same_episodes_exactly_and_a_seeded_reset_starts_anew():
    space = gymnasium.spaces.Box(-1.0, 1.0, (2,))
    space.seed(5)
    actions = [space.sample() for _ in range(150)]
    one = gymnasium.make("astrobaby/BeaconPlanar-v0", max_steps=50)
    two = gymnasium.make("astrobaby/BeaconPlanar-v0", max_steps=50)
    try:
        a = rollout(one, 11, actions)
        two.reset(seed=3)
        for x in actions[:30]:
            two.step(x)  # a used environment, then a seeded reset: the same as a fresh one
        b = rollout(two, 11, actions)
        assert first_difference(a, b) is None, f"the rollouts differ at step {first_difference(a, b)}"
        c = rollout(one, 12, actions)
        assert not np.array_equal(a[0], c[0])
        assert len(one.unwrapped.episodes.finished) == 3  # 150 steps of episodes of 50
    finally:
        one.close()
        two.close()


def test_command_levels_are_the_learner_s_action_grid():
    box = gymnasium.make("astrobaby/Beacon-v0").unwrapped
    levels = gymnasium.make("astrobaby/Beacon-v0", actions="levels").unwrapped
    try:
        assert levels.action_space == gymnasium.spaces.MultiDiscrete([5, 5, 5, 5])
        assert box.action_space == gymnasium.spaces.Box(-1.0, 1.0, (4,), np.float32)
        np.testing.assert_array_equal(levels.interface.grid[0], [-1.0, -0.5, 0.0, 0.5, 1.0])
        index = np.array([4, 0, 3, 2])
        a = rollout(box, 1, [levels.interface.grid[np.arange(4), index]] * 5)
        b = rollout(levels, 1, [index] * 5)
        assert first_difference(a, b) is None
        c = rollout(box, 1, [np.array([7.0, -3.0, 0.5, 0.0])] * 5)  # out of range: clipped to the bounds
        assert first_difference(a, c) is None
    finally:
        box.close()
        levels.close()


def test_render_draws_the_path_of_the_episode():
    env = gymnasium.make("astrobaby/BeaconPlanar-v0", render_mode="rgb_array")
    try:
        env.reset(seed=1)
        for _ in range(10):
            env.step(np.array([1.0, 0.3], dtype=np.float32))
        frame = env.render()
        assert frame.shape == (480, 480, 3) and frame.dtype == np.uint8
        assert frame.min() < 100 < frame.max()  # something drawn on white
        plain = gymnasium.make("astrobaby/BeaconPlanar-v0")
        plain.reset(seed=1)
        assert plain.render() is None
        plain.close()
    finally:
        env.close()


def test_two_processes_each_step_a_plant_of_their_own():
    ids = ["astrobaby.gym:astrobaby/BeaconPlanar-v0"] * 2  # module:id, so that a spawned process registers them
    vector = gymnasium.vector.AsyncVectorEnv([lambda i=i: gymnasium.make(i) for i in ids])
    space = gymnasium.spaces.Box(-1.0, 1.0, (2,))
    space.seed(2)
    actions = [np.stack([space.sample(), space.sample()]) for _ in range(30)]
    try:
        obs, _ = vector.reset(seed=[21, 22])
        seen = [obs]
        for a in actions:
            obs, reward, terminated, truncated, _ = vector.step(a)
            assert not terminated.any() and not truncated.any()
            seen.append(obs)
        pids = {p.pid for p in vector.processes}
        assert len(pids) == 2 and all(p.is_alive() for p in vector.processes)
    finally:
        vector.close()
    for i, seed in enumerate((21, 22)):
        env = gymnasium.make("astrobaby/BeaconPlanar-v0")
        alone = rollout(env, seed, [a[i] for a in actions])
        env.close()
        np.testing.assert_array_equal(np.stack([s[i] for s in seen]), np.stack([alone[0]] + [r[0] for r in alone[1:]]))


# -- the external input, registration, bad input ------------------------------------------------


def test_the_external_input_is_a_slave():
    check_slave(
        lambda: external_input("agent", {"inputs": {"percept": 3, "goal": 0}, "outputs": {"action": 2}}),
        inputs={"percept": np.array([1.0, 2.0, 3.0]), "goal": 1.0},
    )


def test_the_ids_are_registered_on_import_and_their_scenarios_found_in_the_checkout():
    assert set(ENVIRONMENTS) <= set(gymnasium.registry)
    astrobaby.gym.register_environments()  # again: no change, no warning
    env = gymnasium.make("astrobaby.gym:astrobaby/Oscillator-v0")
    assert env.unwrapped.spec.id == "astrobaby/Oscillator-v0"
    env.close()


def test_a_missing_fmu_says_in_one_line_how_to_build_it(tmp_path):
    (tmp_path / "scenarios").mkdir()
    shutil.copy(ROOT / "scenarios" / "thruster_fmu2.yaml", tmp_path / "scenarios")
    with pytest.raises(ScenarioError, match=r"no such file; build it first: python fmus/thruster/build.py$") as exc:
        gymnasium.make(FMU_ID, scenario=tmp_path / "scenarios" / "thruster_fmu2.yaml")
    assert "\n" not in str(exc.value)


def test_a_scenario_not_installed_asks_for_its_path(monkeypatch, tmp_path):
    monkeypatch.setattr(astrobaby.gym.registration, "SCENARIOS", tmp_path)
    with pytest.raises(ScenarioError, match="scenarios/beacon.yaml is not next to .*pass scenario=PATH"):
        gymnasium.make("astrobaby/Beacon-v0")


def planar(**change) -> dict:
    data, _ = load(ROOT / "scenarios" / "beacon_planar.yaml")
    data.update(change)
    return data


@pytest.mark.parametrize(
    "make_env, error, message",
    [
        (lambda: ScenarioEnv(planar(episodes=None)), ScenarioError, "needs a scenario with an 'episodes:' block"),
        (lambda: ScenarioEnv(planar(), agent="pilot"), ScenarioError, "no component called 'pilot' to take out"),
        (lambda: ScenarioEnv(planar(), agent="robot"), ScenarioError, "'exudyn-robot' cannot be taken out"),
        (lambda: ScenarioEnv(planar(), actions="discrete"), ValueError, "actions: 'box' or 'levels'"),
        (lambda: ScenarioEnv(planar(), render_mode="human"), ValueError, "render_mode: one of"),
        (lambda: ScenarioEnv(planar(), max_steps=0), ValueError, "max_steps: an int > 0"),
        (lambda: ScenarioEnv(planar(), horizon=3), TypeError, "horizon"),
        (lambda: ScenarioEnv(ROOT / "scenarios" / "nothing.yaml"), ScenarioError, "nothing.yaml: cannot read"),
    ],
)
def test_bad_input_is_one_error(make_env, error, message):
    with pytest.raises(error, match=message):
        make_env()


def test_bad_actions_and_calls_out_of_order_are_errors():
    data = planar()
    data["components"]["learner"]["parameters"]["action"] = {"levels": "many"}
    with pytest.raises(ScenarioError, match=r"components.learner.parameters.action.levels: "):
        ScenarioEnv(data)
    env, levels = ScenarioEnv(planar()), ScenarioEnv(planar(), actions="levels")
    try:
        with pytest.raises(gymnasium.error.ResetNeeded):
            env.step(np.zeros(2))
        env.reset(seed=1)
        levels.reset(seed=1)
        for bad in (np.zeros(3), np.array([np.nan, 0.0])):
            with pytest.raises(ValueError, match="2 finite commands"):
                env.step(bad)
        with pytest.raises(ValueError, match=r"levels are 0..4"):
            levels.step(np.array([5, 0]))
        with pytest.raises(ValueError, match="takes no options"):
            env.reset(options={"start": 0})
    finally:
        env.close()
        levels.close()
    env.close()  # again: nothing


def test_the_checkout_s_gym_folder_is_not_the_gym_package():
    proc = subprocess.run([sys.executable, "-c", "import gym"], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode != 0 and "ImportError: " in proc.stderr and "import astrobaby.gym instead" in proc.stderr
