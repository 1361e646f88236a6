"""Small Python slaves for testing the master (registered as ``test-*`` types)."""

from __future__ import annotations

import numpy as np

from astrobaby.cosim.params import Params, validate
from astrobaby.cosim.registry import register
from astrobaby.cosim.slave import Slave, StepStatus, Variable


class IntegratorParams(Params):
    size: int = 1
    x0: float = 0.0
    nan_at: float | None = None


class Integrator(Slave):
    """x(t + dt) = x(t) + u dt, exactly (forward Euler on a held input)."""

    def __init__(self, name, p: IntegratorParams):
        self.name, self.p = name, p
        shape = (p.size,) if p.size > 1 else ()
        self._vars = [Variable("u", "input", shape), Variable("x", "output", shape), Variable("x0", "parameter", ())]
        self._x0 = p.x0

    def variables(self):
        return self._vars

    def setup(self, start_time):
        self.u = np.zeros(self.p.size)
        self.x = np.full(self.p.size, self._x0)
        self.t = start_time

    def set(self, values):
        for k, v in values.items():
            if k == "u":
                self.u[:] = v
            elif k == "x0":
                self._x0 = float(v)
            else:
                raise KeyError(k)

    def step(self, t, dt):
        self.x = self.x + self.u * dt
        self.t = t + dt
        if self.p.nan_at is not None and self.t >= self.p.nan_at - 1e-12:
            self.x[:] = np.nan
        return StepStatus.OK

    def get(self, names):
        vals = {"u": self.u, "x": self.x, "x0": self._x0}
        out = []
        for n in names:
            v = vals[n]
            out.append(
                v.copy()
                if isinstance(v, np.ndarray) and self.p.size > 1
                else (float(v[0]) if isinstance(v, np.ndarray) else v)
            )
        return out

    @property
    def can_get_state(self):
        return True

    def get_state(self):
        return (self.x.copy(), self.u.copy(), self.t)

    def set_state(self, s):
        self.x, self.u, self.t = s[0].copy(), s[1].copy(), s[2]

    def reset(self, start_time):
        self.setup(start_time)


@register("test-integrator")
def integrator(name, parameters):
    return Integrator(name, validate(IntegratorParams, parameters))


class EulerParams(Params):
    h_max: float = 1e9
    u: float = 1.0


class Euler(Slave):
    """x += f(x, u) dt with one explicit Euler step per call, f = u - x; discards dt > h_max."""

    def __init__(self, name, p: EulerParams):
        self.name, self.p = name, p
        self.steps_taken: list[float] = []

    def variables(self):
        return [Variable("u", "input"), Variable("x", "output")]

    def setup(self, start_time):
        self.x, self.u = 0.0, self.p.u

    def set(self, values):
        self.u = float(values.get("u", self.u))

    def step(self, t, dt):
        if dt > self.p.h_max + 1e-12:
            return StepStatus.DISCARD
        self.x += (self.u - self.x) * dt
        self.steps_taken.append(dt)
        return StepStatus.OK

    def get(self, names):
        return [self.x if n == "x" else self.u for n in names]

    @property
    def can_get_state(self):
        return True

    def get_state(self):
        return (self.x, self.u)

    def set_state(self, s):
        self.x, self.u = s


@register("test-euler")
def euler(name, parameters):
    return Euler(name, validate(EulerParams, parameters))


class GainParams(Params):
    gain: float = 1.0
    offset: float = 0.0


class Gain(Slave):
    """y = gain * u + offset, with direct feedthrough (no state)."""

    def __init__(self, name, p: GainParams):
        self.name, self.p, self.u = name, p, 0.0

    def variables(self):
        return [Variable("u", "input"), Variable("y", "output", direct_feedthrough=True)]

    def setup(self, start_time):
        self.u = 0.0

    def set(self, values):
        self.u = float(values["u"])

    def step(self, t, dt):
        return StepStatus.OK

    def get(self, names):
        return [self.p.gain * self.u + self.p.offset if n == "y" else self.u for n in names]


@register("test-gain")
def gain(name, parameters):
    return Gain(name, validate(GainParams, parameters))


class DoubleIntegratorParams(Params):
    alpha: float = 0.2  # acceleration per unit command
    noise: float = 5e-4
    seed: int = 0


class DoubleIntegrator(Slave):
    """x'' = alpha u, integrated exactly over a held command; output y = x + noise, parameter x0."""

    def __init__(self, name, p: DoubleIntegratorParams):
        self.name, self.p = name, p
        self.x0 = 0.0

    def variables(self):
        return [
            Variable("u", "input", (1,)),
            Variable("y", "output", (1,)),
            Variable("x", "output"),
            Variable("x0", "parameter"),
        ]

    def setup(self, start_time):
        self.rng = np.random.default_rng(self.p.seed)
        self.x, self.v, self.u = self.x0, 0.0, 0.0
        self._y = np.array([self.x])

    def set(self, values):
        if "u" in values:
            self.u = float(np.clip(values["u"][0], -1, 1))
        if "x0" in values:
            self.x0 = float(values["x0"])

    def step(self, t, dt):
        a = self.p.alpha * self.u
        self.x += self.v * dt + 0.5 * a * dt * dt
        self.v += a * dt
        self._y = np.array([self.x + self.rng.normal(0, self.p.noise)])
        return StepStatus.OK

    def get(self, names):
        return [{"y": self._y, "x": self.x, "u": np.array([self.u]), "x0": self.x0}[n] for n in names]

    def reset(self, start_time):
        self.x, self.v, self.u = self.x0, 0.0, 0.0
        self._y = np.array([self.x])


@register("test-double-integrator", seeded=True)
def double_integrator(name, parameters):
    return DoubleIntegrator(name, validate(DoubleIntegratorParams, parameters))
