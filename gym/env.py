"""Any scenario with episodes as a Gymnasium environment, its controller an agent written elsewhere.

:class:`ScenarioEnv` takes the scenario's controller out (:mod:`astrobaby.gym.wiring`) and steps
the rest through the master -- :class:`~astrobaby.cosim.execution.Execution` over the scenario's
:class:`~astrobaby.cosim.algorithm.FixedStepAlgorithm` -- one communication step per ``step``.
The episodes are the scenario's own :class:`~astrobaby.cosim.manipulators.Episodes`, driven
from here: it draws each start from the ``reset:`` ranges, resets the plant, and judges the reach
criterion exactly as in ``astrobaby run``; only the next episode begins at ``reset()`` rather
than right at the end of the last one (no step comes in between, so it is the same episode), so
that a terminal state stays until then.  docs/gym.md describes the environment for its users.

Seeding: ``reset(seed=S)`` builds the co-simulation as ``astrobaby run --seed S`` builds it --
every component's seed derived from ``S`` (the plant's sensor noise), the episode starts drawn by
the Episodes' generator -- and that generator is the environment's ``np_random``.  So the same
seed and the same actions give what ``astrobaby run --seed S`` gives with those actions played
by a ``schedule``: the same starts, the same trajectories, the same ``reached``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal

import gymnasium
import numpy as np
from gymnasium import spaces

from astrobaby.cosim.errors import ScenarioError
from astrobaby.cosim.execution import Execution
from astrobaby.cosim.scenario import scenario_from_data
from astrobaby.cosim.yamlsrc import Lines, load

from .external import external_input  # noqa: F401  (registers the external-input type)
from .wiring import agent_interface, take_out

__all__ = ["ScenarioEnv"]

Actions = Literal["box", "levels"]


def _read(scenario: str | Path | Mapping[str, Any]) -> tuple[dict, Lines, Path | None]:
    """A scenario file's data and lines, or plain data (relative file parameters: from the working folder)."""
    if isinstance(scenario, Mapping):
        return dict(scenario), Lines("<scenario data>", {}), None
    if isinstance(scenario, (str, Path)):
        data, lines = load(scenario)
        if not isinstance(data, dict):
            raise ScenarioError(f"{scenario}: a scenario is a mapping of fields (name, step, components, ...)")
        return data, lines, Path(scenario)
    raise TypeError(f"scenario: a path or the data of a scenario, got {type(scenario).__name__}")


class ScenarioEnv(gymnasium.Env):
    """A scenario with ``episodes:`` as a Gymnasium environment (docs/gym.md).

    Parameters
    ----------
    scenario : str, Path or mapping
        A scenario file, or its data (as the file holds it).
    agent : str
        The controller component taken out (a ``schema-learner`` or ``random-policy``).
    actions : {"box", "levels"}
        ``"box"``: a ``Box`` from the controller's ``action.low`` to ``action.high`` (a command out
        of range is clipped); ``"levels"``: a ``MultiDiscrete`` of ``action.levels`` command levels
        per channel, equally spaced over the same range (the learner's own action set).
    max_steps : int, optional
        Steps after which an episode is truncated (default: the scenario's ``episodes.max_steps``).
    render_mode : {"rgb_array"}, optional
        ``render()`` draws the episode: the plant's path seen from above, or the observation
        against time for a plant without a ``position`` output.

    Attributes
    ----------
    interface : AgentInterface
        What the controller exchanged: its inputs (the observation), goal, target, command levels.
    execution : Execution or None
        The co-simulation being run (None after ``close``).
    episodes : Episodes or None
        Its episodes manipulator; ``episodes.finished`` holds every episode ended since the last
        seeded reset, as ``astrobaby run`` writes them to ``episodes.csv`` (its ``count`` is the
        environment's: one more than have ended, so that an end begins no episode before ``reset``).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 5}

    def __init__(
        self,
        scenario: str | Path | Mapping[str, Any],
        agent: str = "learner",
        actions: Actions = "box",
        max_steps: int | None = None,
        render_mode: str | None = None,
    ):
        if actions not in ("box", "levels"):
            raise ValueError(f"actions: 'box' or 'levels', got {actions!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        if max_steps is not None and (type(max_steps) is not int or max_steps <= 0):
            raise ValueError(f"max_steps: an int > 0, got {max_steps!r}")
        data, lines, path = _read(scenario)
        self.interface = agent_interface(data, agent, lines)
        self._scenario = scenario_from_data(take_out(data, self.interface, max_steps), lines, path)
        spec = self._scenario.spec
        self.plant = spec.episodes.component
        self.actions = actions
        self.render_mode = render_mode
        self.metadata = {**type(self).metadata, "render_fps": 1.0 / spec.step}
        iface = self.interface
        self.observation_space = spaces.Box(-np.inf, np.inf, (iface.observation_size,), np.float32)
        if actions == "box":
            self.action_space = spaces.Box(iface.low.astype(np.float32), iface.high.astype(np.float32))
        else:
            self.action_space = spaces.MultiDiscrete(np.full(iface.grid.shape[0], iface.grid.shape[1]))
        self._inputs = [n for n, _ in iface.inputs]
        self._rows = np.arange(iface.grid.shape[0])
        self.execution: Execution | None = None
        self.episodes = None
        self._build(spec.seed)  # every error of the scenario (a missing FMU) now, not at the first reset

    # -- the co-simulation ----------------------------------------------------------

    def _build(self, seed: int) -> None:
        """A new co-simulation of the scenario with ``seed`` (not set up yet); the old one closed."""
        self.close()
        built = self._scenario.build(seed=seed)
        spec = self._scenario.spec
        self.execution = Execution(built.algorithm, spec.step, spec.start_time)
        self.episodes = built.episodes
        self._port = built.system.slaves[self.interface.name]
        self._seed, self._started, self._ended = seed, False, False
        plant = built.system.slaves[self.plant]
        outputs = {v.name for v in plant.variables() if v.causality == "output"}
        self._path = "position" in outputs
        self._beacon_name = next(
            (n for n in ("beacon", "beacon_position") if n in {v.name for v in plant.variables()}), None
        )

    def _start(self) -> None:
        """Set the system up and begin the first episode, judged at its start as ``astrobaby run`` does."""
        execution = self.execution
        try:
            execution.initialize()
            self.episodes.simulation_initialized(execution)  # draws the start, resets the plant, exchanges
            if self._judge() is not None:  # a start within reach ends a 0-step episode, as in a run
                self.episodes.simulation_initialized(execution)
        except BaseException as exc:
            execution.close(exc)
            self.execution = None
            raise
        self._started = True

    def _judge(self):
        """The Episodes' judgement of the values now: the episode record if it ended, else None.

        Episodes ends an episode at the start of the next step and begins the next one there; here
        the next one begins at ``reset()``, so that a terminal state stays until then.  The count
        of episodes is set to one more than have ended: an end makes the episodes done, and
        Episodes begins none.
        """
        episodes = self.episodes
        ended = len(episodes.finished)
        episodes.count = ended + 1
        episodes.step_commencing(self.execution)
        return episodes.finished[-1] if len(episodes.finished) > ended else None

    def _observe(self) -> np.ndarray:
        """The observation (float64): what the system now sends to the controller's inputs."""
        return self.interface.observation(self._port.received(self._inputs))

    # -- Gymnasium -----------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Begin an episode at a start drawn from the scenario's ``reset:`` ranges; ``(observation, info)``.

        ``seed``: build the co-simulation as ``astrobaby run --seed seed`` does (module docstring);
        without it, the next episode of the running one (the first reset without a seed draws a seed
        from the operating system).  ``options``: none.
        """
        if options:
            raise ValueError(f"ScenarioEnv.reset takes no options, got {sorted(options)}")
        super().reset(seed=seed)
        if seed is not None or not self._started or self.execution is None:
            wanted = self.np_random_seed
            if self.execution is None or self._started or self._seed != wanted:
                self._build(wanted)
            self._start()
            self._np_random = self.episodes.rng  # the episode starts' generator is the env's np_random
        else:  # the next episode: its start drawn, the plant reset
            self.episodes.simulation_initialized(self.execution)
        self._ended = False
        self._steps = 0
        obs = self._observe()
        self._cost = self.interface.cost(obs)
        self._trace_start(obs)
        return obs.astype(np.float32), self._info()

    def step(self, action):
        """Hold ``action`` for one communication step; ``(observation, reward, terminated, truncated, info)``.

        The reward is the decrease of the goal's cost ``|goal - target|`` over the step; ``terminated``:
        the episode's reach criterion holds; ``truncated``: ``max_steps`` steps without it.
        """
        if not self._started or self.execution is None:
            raise gymnasium.error.ResetNeeded("ScenarioEnv: call reset() before step()")
        if self._ended:
            raise gymnasium.error.ResetNeeded("ScenarioEnv: the episode has ended; call reset()")
        execution, name = self.execution, self.interface.name
        self._port.hold({"action": self._command(action)})
        execution.algorithm.read_outputs(name, execution.time)  # the action acts in this step, whatever the order
        execution.step()
        execution.algorithm.set_inputs(name)
        obs = self._observe()
        cost = self.interface.cost(obs)
        reward, self._cost = self._cost - cost, cost
        self._steps += 1
        self._trace(obs)
        terminated = truncated = False
        record = self._judge()
        if record is not None:
            self._ended = True
            terminated = bool(record.reached)
            truncated = not terminated
        return obs.astype(np.float32), float(reward), terminated, truncated, self._info()

    def _command(self, action) -> np.ndarray:
        """The commands (float64) of an action of :attr:`action_space`."""
        grid = self.interface.grid
        if self.actions == "levels":
            index = np.asarray(action).reshape(-1)
            if index.shape != self._rows.shape or index.dtype.kind not in "iu":
                raise ValueError(f"action: {grid.shape[0]} integer levels, got {action!r}")
            if np.any(index < 0) or np.any(index >= grid.shape[1]):
                raise ValueError(f"action: levels are 0..{grid.shape[1] - 1}, got {action!r}")
            return grid[self._rows, index]
        value = np.asarray(action, dtype=float).reshape(-1)
        if value.shape != self._rows.shape or not np.all(np.isfinite(value)):
            raise ValueError(f"action: {grid.shape[0]} finite commands, got {action!r}")
        return np.clip(value, self.interface.low, self.interface.high)

    def _info(self) -> dict[str, Any]:
        return {"time": self.execution.time, "steps": self._steps, "cost": self._cost}

    # -- rendering -----------------------------------------------------------------

    def _trace_start(self, obs: np.ndarray) -> None:
        self._times, self._observations, self._positions = [], [], []
        self._trace(obs)

    def _trace(self, obs: np.ndarray) -> None:
        """Keep what a frame draws (only with a render mode)."""
        if self.render_mode is None:
            return
        self._times.append(self.execution.time)
        self._observations.append(obs)
        if self._path:
            plant = self.execution.system.slaves[self.plant]
            self._positions.append(np.asarray(plant.get(["position"])[0], dtype=float))

    def _beacon(self) -> np.ndarray | None:
        """Where the beacon is: the robot's ``beacon`` output, or the C plant's ``beacon_position`` parameter."""
        if self._beacon_name is None:
            return None
        try:
            return np.asarray(self.execution.system.slaves[self.plant].get([self._beacon_name])[0], dtype=float)
        except Exception:  # a parameter an FMU does not let us read: no beacon drawn
            return None

    def render(self):
        """An RGB frame (uint8, height x width x 3) of the episode so far, or None without a render mode."""
        if self.render_mode is None or self.execution is None or not self._started:
            return None
        from .render import path_frame, signal_frame

        title = f"{self._scenario.spec.name}: t = {self.execution.time:.1f} s, step {self._steps}"
        if self._positions:
            return path_frame(np.array(self._positions), self._beacon(), title)
        names = [f"{n}[{k}]" if size else n for n, size in self.interface.inputs for k in range(max(1, size))]
        return signal_frame(self._times, np.array(self._observations), names, self.interface.target, title)

    def close(self) -> None:
        """Terminate every slave (also when called again)."""
        execution, self.execution = self.execution, None
        if execution is not None:
            execution.close()
