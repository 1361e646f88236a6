"""The ``exudyn-robot`` slave: the thruster robot in its world, as a co-simulation Slave.

Variables
---------
Inputs
    ``thrust`` (n_channels,): commands, clipped to each channel's range (the steps in which
    a channel's command was clipped are counted: :meth:`ExudynRobot.summary`);
    ``external_force`` (3, N, world frame): an extra force (default zero).
Parameters (``set()`` them; they take effect at the next ``reset()``)
    ``start_position`` (m, world), ``start_rotation`` (rotation vector, rad),
    ``start_velocity`` (m/s, world), ``start_angular_velocity`` (rad/s, body),
    ``beacon_position`` (m, world; static and constant-velocity beacons).
    The sensor noise generator is seeded from the ``seed`` parameter at setup
    and runs on across resets, so every episode sees fresh noise; a run that
    continues an earlier one continues it (``run_state`` / ``continue_run``).
Outputs (values at the end of the last step)
    ``sensors``: the sensor vector (see :class:`astrobaby.plant.parameters.SensorParams`),
    the only output with noise and dropout; noise-free geometry: ``distance``
    (m), ``angles`` (yaw, pitch, off_axis, rad), ``position`` (m, world),
    ``velocity`` (m/s, world), ``rotation`` (rotation vector, rad; Exudyn's
    runs on continuously, its norm up to 2 pi), ``angular_velocity`` (rad/s, body), ``beacon`` (m,
    world), ``collisions`` (count of obstacle entries since the last reset),
    ``force`` (N, body) and ``torque`` (N m, body) applied during the last step.

The world force (currents + ``external_force``) is evaluated at the start of
each control step and held during it.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from astrobaby.cosim.errors import ParameterError, SlaveError
from astrobaby.cosim.params import validate
from astrobaby.cosim.registry import register
from astrobaby.cosim.slave import Slave, StepStatus, Variable

from .optimal import axis_limits, t_optimal, turn_acceleration
from .parameters import RobotParams, sensor_groups, thruster_layout
from .sensors import SensorSuite, target_reading, to_body
from .world import Beacon, Currents, Obstacles

if TYPE_CHECKING:
    from .model import RigidBodyModel

__all__ = ["ExudynRobot", "RobotState", "exudyn_robot"]

START_NAMES = ("start_position", "start_rotation", "start_velocity", "start_angular_velocity", "beacon_position")


@dataclass(frozen=True)
class RobotState:
    """A complete snapshot of an :class:`ExudynRobot` (see ``get_state``)."""

    time: float
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    rng: dict
    held: np.ndarray | None
    sensors: np.ndarray
    distance: float
    angles: tuple[float, float, float]
    collisions: int
    inside: np.ndarray
    beacon: np.ndarray
    beacon_start: np.ndarray
    thrust: np.ndarray
    external_force: np.ndarray
    force: np.ndarray
    torque: np.ndarray
    starts: dict
    seed: int
    t_optimal: float
    clipped: tuple[bool, ...] | None = None


def _variables(n_thrust: int, n_sensors: int, channel_names: Sequence[str], sensor_names) -> list[Variable]:
    V = Variable
    vec = (3,)
    return [
        V("thrust", "input", (n_thrust,), description="commands: " + ", ".join(channel_names)),
        V("external_force", "input", vec, unit="N", description="extra force, world frame"),
        V("start_position", "parameter", vec, unit="m", description="at reset, world"),
        V("start_rotation", "parameter", vec, unit="rad", description="rotation vector at reset"),
        V("start_velocity", "parameter", vec, unit="m/s", description="at reset, world"),
        V("start_angular_velocity", "parameter", vec, unit="rad/s", description="at reset, body"),
        V("beacon_position", "parameter", vec, unit="m", description="at reset, world"),
        V("sensors", "output", (n_sensors,), description="noisy sensors: " + ", ".join(sensor_names)),
        V("distance", "output", (), unit="m", description="to the beacon"),
        V("angles", "output", vec, unit="rad", description="yaw, pitch, off_axis of the beacon"),
        V("position", "output", vec, unit="m", description="world"),
        V("velocity", "output", vec, unit="m/s", description="world"),
        V("rotation", "output", vec, unit="rad", description="rotation vector body->world"),
        V("angular_velocity", "output", vec, unit="rad/s", description="body frame"),
        V("beacon", "output", vec, unit="m", description="beacon position, world"),
        V("collisions", "output", (), description="obstacle entries since reset"),
        V("force", "output", vec, unit="N", description="thruster force in the last step, body"),
        V("torque", "output", vec, unit="N m", description="thruster torque in the last step, body"),
        V("t_optimal", "output", (), unit="s", description="time-optimal bound from this episode's start"),
    ]


class ExudynRobot(Slave):
    """The thruster robot: an Exudyn rigid body, thrusters, beacon, currents, obstacles.

    Parameters
    ----------
    name : str
        Instance name (used in error messages).
    params : RobotParams
        Validated parameters.
    """

    def __init__(self, name: str, params: RobotParams):
        self.name = name
        self.params = params
        self.layout = thruster_layout(params)
        self._limits = axis_limits(self.layout)  # largest torque per axis, forward force
        self.suite = SensorSuite(sensor_groups(params.sensors))
        self._vars = _variables(len(self.layout), len(self.suite), self.layout.names, self.suite.names())
        self._var_names = {v.name for v in self._vars}
        self._starts = {k: np.array(getattr(params, k), dtype=float) for k in START_NAMES[:-1]}
        self._starts["beacon_position"] = np.array(params.beacon.position, dtype=float)
        self._u = [0.0] * len(self.layout)  # clipped commands
        self._clipped: list[bool] | None = None  # per channel: was the command in _u clipped; None: none was
        self._clip_counts = [0] * len(self.layout)  # per channel: steps taken with a clipped command
        self._u_shape = (len(self.layout),)
        self._ranges = list(zip(self.layout.lo.tolist(), self.layout.hi.tolist()))
        self._f_ext = np.zeros(3)
        self._seed = params.seed
        self._model: RigidBodyModel | None = None
        self._getters_cache: dict[tuple, list] = {}
        self._last_names: list[str] | None = None
        self._last_getters: list = []

    # -- contract ----------------------------------------------------------------------
    def variables(self) -> list[Variable]:
        return list(self._vars)

    @property
    def can_get_state(self) -> bool:
        return True

    def setup(self, start_time: float) -> None:
        p = self.params
        self._start_time = float(start_time)
        from .model import RigidBodyModel  # Exudyn is loaded when a robot is first set up, not to validate one

        self._model = RigidBodyModel(p.mass, p.inertia_tensor(), p.substeps)
        q0, v0 = self._start_coordinates()
        self._model.build(self._start_time, q0, v0)
        self._rng = np.random.default_rng(self._seed)
        self._beacon_motion = Beacon(p.beacon.position, p.beacon.velocity, p.beacon.path)
        self._currents = Currents(p.currents.force, p.currents.amplitude, p.currents.period, p.currents.wavenumber)
        obs = p.obstacles
        self._obstacles = Obstacles([o.center for o in obs], [o.radius for o in obs], p.radius)
        self._prepare_hot_path()
        self._begin_episode()

    def reset(self, start_time: float) -> None:
        """Episode reset: the start values (``start_*``, ``beacon_position``) as set now,
        the clock at ``start_time`` (s), collisions 0, no held sensor readings.

        The Exudyn system and solver are kept (coordinates are overwritten).  The
        noise generator is not re-seeded: it runs on, so episodes see fresh noise
        (and the whole run stays reproducible from the seed given at setup).
        """
        self._require_setup("reset")
        self._start_time = float(start_time)
        q0, v0 = self._start_coordinates()
        self._model.set_coordinates(q0, v0, None, self._start_time)
        self._begin_episode()

    def set(self, values: Mapping[str, Any]) -> None:
        for name, value in values.items():
            if name == "thrust":
                if not (type(value) is np.ndarray and value.shape == self._u_shape):
                    value = self._vector(name, value, len(self._u))
                # clip in plain Python (4-6 channels: faster than NumPy); NaN passes and
                # is caught by the state check after the step.  A clipped element is another object.
                raw = value.tolist()
                self._u = u = [lo if a < lo else (hi if a > hi else a) for a, (lo, hi) in zip(raw, self._ranges)]
                self._clipped = None if u == raw else [a is not b for a, b in zip(u, raw)]
            elif name == "external_force":
                self._f_ext[:] = self._vector(name, value, 3)
                self._world_dirty = True
            elif name in self._starts:
                self._starts[name] = self._vector(name, value, 3).copy()
            elif name in self._var_names:
                raise SlaveError(f"{self.name}: {name!r} is an output and cannot be set")
            else:
                raise SlaveError(f"{self.name}: no input or parameter called {name!r}")

    def step(self, t: float, dt: float) -> StepStatus:
        u = self._u
        W = [0.0] * 6
        for i, j, b in self._B_nonzero:  # W = [B_F; B_T] @ u over the nonzero entries
            W[i] += b * u[j]
        self._F, self._T = F, T = W[:3], W[3:]
        set_load = self._set_load
        set_load(self._load_force, "loadVector", F)
        set_load(self._load_torque, "loadVector", T)
        if self._world_dirty:
            self._apply_world_force(t)
        ok = self._advance(t, dt)
        qs, vs = self._q.tolist(), self._v.tolist()
        if not (ok and math.isfinite(sum(qs) + sum(vs))):
            raise SlaveError(
                f"{self.name}: non-finite state (or solver failure) in the step from t={t} s to {t + dt} s; thrust={u}"
            )
        self._time = t + dt
        if self._clipped is not None:
            counts = self._clip_counts
            for j, c in enumerate(self._clipped):
                if c:
                    counts[j] += 1
        if self._world_changes:
            self._update_world(qs)
        self._qs, self._vs = qs, vs
        self._measure()
        return StepStatus.OK

    def get(self, names: Sequence[str]) -> list[Any]:
        if names != self._last_names:  # the master asks with the same list every step
            key = tuple(names)
            getters = self._getters_cache.get(key)
            if getters is None:
                getters = self._getters_cache[key] = [self._getter(n) for n in key]
            self._last_names, self._last_getters = list(names), getters
        return [g() for g in self._last_getters]

    def get_state(self) -> RobotState:
        self._require_setup("get_state")
        q, v, a, time = self._model.get_coordinates()
        held = None if self.suite.held is None else self.suite.held.copy()
        return RobotState(
            time=self._time,
            q=q,
            v=v,
            a=a,
            rng=copy.deepcopy(self._rng.bit_generator.state),
            held=held,
            sensors=self._sensors.copy(),
            distance=self._distance,
            angles=self._angles,
            collisions=self._collisions,
            inside=self._inside.copy(),
            beacon=self._beacon.copy(),
            beacon_start=self._beacon_motion.position.copy(),
            thrust=np.array(self._u),
            external_force=self._f_ext.copy(),
            force=np.array(self._F),
            torque=np.array(self._T),
            starts={k: s.copy() for k, s in self._starts.items()},
            seed=self._seed,
            t_optimal=self._t_optimal,
            clipped=None if self._clipped is None else tuple(self._clipped),
        )

    def set_state(self, state: RobotState) -> None:
        self._require_setup("set_state")
        if not isinstance(state, RobotState):
            raise SlaveError(f"{self.name}: set_state needs a RobotState, got {type(state).__name__}")
        self._model.set_coordinates(state.q, state.v, state.a, state.time)
        self._q, self._v = self._model.q, self._model.v
        self._qs, self._vs = self._q.tolist(), self._v.tolist()
        self._time = state.time
        self._rng.bit_generator.state = copy.deepcopy(state.rng)
        self.suite.held = None if state.held is None else state.held.copy()
        self._sensors = state.sensors.copy()
        self._distance, self._angles = state.distance, state.angles
        self._collisions = state.collisions
        self._inside = state.inside.copy()
        self._beacon = state.beacon.copy()
        self._beacon_l = self._beacon.tolist()
        self._beacon_motion.position = state.beacon_start.copy()
        self._u = state.thrust.tolist()
        self._clipped = None if state.clipped is None else list(state.clipped)
        self._f_ext[:] = state.external_force
        self._F, self._T = state.force.tolist(), state.torque.tolist()
        self._starts = {k: s.copy() for k, s in state.starts.items()}
        self._seed = state.seed
        self._t_optimal = state.t_optimal
        self._world_dirty = True

    def run_state(self) -> dict[str, Any]:
        """The sensor noise generator's state (a run continued from here draws on from it)."""
        self._require_setup("run_state")
        return {"noise": self._rng.bit_generator.state}

    def continue_run(self, state: Any) -> None:
        """Take up the noise generator's state of :meth:`run_state` (after setup)."""
        self._require_setup("continue_run")
        try:
            self._rng.bit_generator.state = state["noise"]
        except (KeyError, TypeError, ValueError) as exc:
            raise SlaveError(
                f"{self.name}: the noise generator's state to continue from is not readable ({exc})"
            ) from None

    def terminate(self) -> None:
        if self._model is not None:
            self._q = self._v = None
            self._model.close()
            self._model = None

    def summary(self) -> dict[str, Any]:
        """For the run's summary.json: ``commands_clipped``, per thrust channel, the steps in which its
        command lay outside the channel's range and was clipped to it."""
        return {"commands_clipped": dict(zip(self.layout.names, self._clip_counts))}

    # -- helpers ----------------------------------------------------------------------
    def _require_setup(self, what: str) -> None:
        if self._model is None or self._model.mbs is None:
            raise SlaveError(f"{self.name}: {what}() before setup()")

    def _vector(self, name: str, value: Any, n: int) -> np.ndarray:
        a = np.asarray(value, dtype=float)
        if a.shape != (n,):
            raise ParameterError(f"{self.name}: {name} must have shape ({n},), got {a.shape}", (name,))
        if not math.isfinite(float(a.sum())):
            raise SlaveError(f"{self.name}: {name} is not finite: {a}")
        return a

    def _start_coordinates(self) -> tuple[np.ndarray, np.ndarray]:
        s = self._starts
        q0 = np.concatenate([s["start_position"], s["start_rotation"]])
        v0 = np.concatenate([s["start_velocity"], s["start_angular_velocity"]])
        return q0, v0

    def _prepare_hot_path(self) -> None:
        """Everything the step needs, prepared once: maps, buffers, load numbers, flags."""
        m = self._model
        B = np.vstack([self.layout.B_F, self.layout.B_T])
        self._B_nonzero = [(int(i), int(j), float(B[i, j])) for i, j in zip(*np.nonzero(B))]
        self._F, self._T = [0.0] * 3, [0.0] * 3
        self._set_load = m.mbs.SetLoadParameter
        self._advance = m.advance
        self._load_force, self._load_torque, self._load_world = (m.load_force, m.load_torque, m.load_world)
        self._currents_active = self._currents.active
        self._beacon_moving = self._beacon_motion.moving
        self._n_obstacles = len(self._obstacles)
        self._world_changes = self._beacon_moving or self._n_obstacles > 0
        names = {g.name for g in self.suite.groups}
        self._has_distance, self._has_angles = "distance" in names, "angles" in names
        self._optional = [n for n in ("rates", "velocity", "obstacle_range", "obstacle_bearing") if n in names]
        self._default_groups = (
            self._has_distance and self._has_angles and not self._optional and self.params.sensors.off_axis
        )
        self._n_angles = 3 if self.params.sensors.off_axis else 2
        self._planes = self.params.sensors.angle_convention == "planes"

    def _begin_episode(self) -> None:
        """Episode start at the current (start) coordinates: clocks, counters, outputs."""
        self._time = self._start_time
        self._q, self._v = self._model.q, self._model.v
        self._qs, self._vs = self._q.tolist(), self._v.tolist()
        self._beacon_motion.position = self._starts["beacon_position"].copy()
        self._beacon_motion.t0 = self._start_time
        self._beacon = self._beacon_motion.at(self._start_time)
        self._beacon_l = self._beacon.tolist()
        self._collisions = 0
        self._inside = self._obstacles.inside(np.array(self._qs[:3]))
        self._t_optimal = self._episode_bound()
        self._F, self._T = [0.0] * 3, [0.0] * 3
        self._world_dirty = True
        self.suite.clear()
        self._measure()

    def _episode_bound(self) -> float:
        """t_optimal (s) from the current (start) pose to the beacon: turn then thrust."""
        torque, forward = self._limits
        x, rv = np.array(self._qs[:3]), self._qs[3:6]
        d_body = np.array(to_body(rv, (self._beacon - x).tolist()))
        dist = float(np.linalg.norm(d_body))
        if dist < 1e-12:
            return 0.0
        d = d_body / dist
        theta = math.acos(max(-1.0, min(1.0, d[0])))
        alpha = turn_acceleration(d, torque, self.params.inertia_tensor())
        return t_optimal(theta, dist, alpha, forward / self.params.mass)

    def _apply_world_force(self, t: float) -> None:
        """World force of this step: currents at the start-of-step position + external force."""
        fw = self._f_ext
        if self._currents_active:
            fw = fw + self._currents.at(np.array(self._qs[:3]), t)
        self._set_load(self._load_world, "loadVector", fw)
        self._world_dirty = self._currents_active  # currents: again next step

    def _update_world(self, qs: list[float]) -> None:
        """After a step: the beacon moves, obstacle entries along the travelled segment count."""
        if self._beacon_moving:
            self._beacon = self._beacon_motion.at(self._time)
            self._beacon_l = self._beacon.tolist()
        if self._n_obstacles:
            n, self._inside = self._obstacles.entries(np.array(self._qs[:3]), np.array(qs[:3]), self._inside)
            self._collisions += n

    def _measure(self) -> None:
        """Noise-free geometry and the sensor reading at the current state."""
        qs = self._qs
        dist, yaw, pitch, off = target_reading(qs[3:6], qs, self._beacon_l, self._planes)
        self._distance, self._angles = dist, (yaw, pitch, off)
        if self._default_groups:
            clean = [dist, yaw, pitch, off]
        else:
            clean = [dist] if self._has_distance else []
            if self._has_angles:
                clean += self._angles[: self._n_angles]
            if self._optional:
                clean += self._optional_values(qs[3:6], qs[:3])
        self._sensors = self.suite.read(clean, self._rng)

    def _optional_values(self, rv: list[float], x: list[float]) -> list[float]:
        out: list[float] = []
        vs = self._vs
        if "rates" in self._optional:
            out += vs[3:6]
        if "velocity" in self._optional:
            out += to_body(rv, vs[:3])
        if "obstacle_range" in self._optional or "obstacle_bearing" in self._optional:
            rng_, yaw, pitch = self._obstacle_reading(rv, x)
            if "obstacle_range" in self._optional:
                out.append(rng_)
            if "obstacle_bearing" in self._optional:
                out += (yaw, pitch)
        return out

    def _obstacle_reading(self, rv: list[float], x: list[float]) -> tuple[float, float, float]:
        """Surface range (m, capped) and yaw, pitch (rad) of the nearest obstacle."""
        max_range = self.params.sensors.obstacle_max_range
        if not self._n_obstacles:
            return max_range, 0.0, 0.0
        surface, k = self._obstacles.nearest(np.array(x))
        if surface >= max_range:
            return max_range, 0.0, 0.0
        _, yaw, pitch, _ = target_reading(rv, x, self._obstacles.centers[k].tolist(), self._planes)
        return surface, yaw, pitch

    def _getter(self, name: str):
        g = {
            "sensors": lambda: self._sensors.copy(),
            "distance": lambda: self._distance,
            "angles": lambda: np.array(self._angles),
            "position": lambda: np.array(self._q[:3]),
            "velocity": lambda: np.array(self._v[:3]),
            "rotation": lambda: np.array(self._q[3:6]),
            "angular_velocity": lambda: np.array(self._v[3:6]),
            "beacon": lambda: self._beacon.copy(),
            "collisions": lambda: float(self._collisions),
            "force": lambda: np.array(self._F),
            "torque": lambda: np.array(self._T),
            "t_optimal": lambda: self._t_optimal,
            "thrust": lambda: np.array(self._u),
            "external_force": lambda: self._f_ext.copy(),
        }.get(name)
        if g is not None:
            return g
        if name in self._starts:
            return lambda: self._starts[name].copy()
        raise SlaveError(f"{self.name}: no variable called {name!r}")


@register("exudyn-robot", seeded=True)
def exudyn_robot(name: str, parameters: Mapping[str, Any] | None) -> ExudynRobot:
    """Factory of the ``exudyn-robot`` component type (validates ``parameters``)."""
    return ExudynRobot(name, validate(RobotParams, parameters))
