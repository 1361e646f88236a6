"""Gymnasium environments from any scenario with episodes, for agents written elsewhere (docs/gym.md).

::

    import gymnasium
    import astrobaby.gym  # registers astrobaby/Beacon-v0, BeaconPlanar-v0, ThrusterFMU-v0, Oscillator-v0

    env = gymnasium.make("astrobaby/BeaconPlanar-v0")
    obs, info = env.reset(seed=1)

- :mod:`~astrobaby.gym.env` -- :class:`ScenarioEnv`, a scenario's controller taken out and its place given to an agent;
- :mod:`~astrobaby.gym.wiring` -- what the controller exchanged, and the scenario rewritten without it;
- :mod:`~astrobaby.gym.external` -- the ``external-input`` component that stands in its place;
- :mod:`~astrobaby.gym.render` -- the frames of ``render_mode="rgb_array"``;
- :mod:`~astrobaby.gym.registration` -- the registered ids and where their scenario files are found.
"""

if __name__ != "astrobaby.gym":  # the checkout's gym/ found as a top-level ``gym`` (the old package's name)
    raise ImportError(f"{__file__} is astrobaby.gym; it is not the gym package (import astrobaby.gym instead)")

from .env import ScenarioEnv  # noqa: E402
from .registration import ENVIRONMENTS, register_environments  # noqa: E402
from .wiring import AgentInterface  # noqa: E402

__all__ = ["ScenarioEnv", "AgentInterface", "ENVIRONMENTS", "register_environments"]

register_environments()
