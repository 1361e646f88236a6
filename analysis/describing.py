"""Describing-function prediction of the attitude chatter (python-control, ``control.descfcn``).

The loop: a static law ``u = F(sigma)`` of the switching variable
``sigma = e + T de/dt`` (``T`` the law's lead, 0 for a law of the angle error
alone) acting on the linearised attitude axis ``e'' = -alpha u``, with the
sampled-data delay of the control step: the zero-order hold (half a step on
average) plus ``d`` whole steps when the controller sees the plant's outputs one
step late (``d = 0`` when, Gauss-Seidel, it steps before the plant).  The
delay is a Pade approximation (:func:`control.pade`), so the linear part is

    H(s) = alpha (1 + T s) pade(tau, n)(s) / s^2,    tau = (d + 1/2) h

and :func:`control.describing_function_response` finds the amplitude ``A`` (of
sigma) and frequency ``omega`` where ``H(j omega) N(A) = -1``.  The angle
error's amplitude is then ``A / |1 + j omega T|``.  Frequencies are searched up
to the Nyquist frequency ``pi / h`` of the control step; of several
intersections the lowest frequency is taken (the higher ones, where the phase
crosses -180 deg - k 360 deg, are the unstable higher modes of a relay loop).

Nonlinearities: :func:`control.relay_hysteresis_nonlinearity` (an ideal relay
when the width is 0), or :class:`MeasuredLaw`, the learned law's own
command-versus-sigma map (interpolated), whose describing function
python-control computes numerically.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import control
import numpy as np
import scipy.optimize

__all__ = ["Loop", "MeasuredLaw", "Prediction", "linear_part", "predict", "gain_balance", "relay", "simulate_loop"]


@dataclass(frozen=True)
class Loop:
    """The linear part of the chatter loop.

    Attributes
    ----------
    alpha : float
        rad/s^2 per unit command.
    delay : float
        Effective delay, s (zero-order hold ``h/2`` plus whole steps).
    lead : float
        ``T`` in ``sigma = e + T de/dt``, s.
    omega_max : float
        Highest frequency searched, rad/s (the Nyquist frequency ``pi / h``).
    pade_order : int
    """

    alpha: float
    delay: float
    lead: float
    omega_max: float
    pade_order: int = 8


class MeasuredLaw(control.DescribingFunctionNonlinearity):
    """A static nonlinearity given as a table ``x -> y`` (interpolated, ends held)."""

    def __init__(self, x, y):
        super().__init__()
        self.x = np.asarray(x, dtype=float)
        self.y = np.asarray(y, dtype=float)

    def __call__(self, x):
        return float(np.interp(x, self.x, self.y))

    def _isstatic(self):
        return True


def relay(bound: float, width: float) -> control.DescribingFunctionNonlinearity:
    """A relay of output +-``bound`` with a hysteresis of half-width ``width`` (0: ideal)."""
    return control.relay_hysteresis_nonlinearity(bound, max(width, 0.0))


def linear_part(loop: Loop) -> control.TransferFunction:
    """``alpha (1 + T s) pade(tau)(s) / s^2`` (see the module docstring)."""
    H = control.tf([loop.alpha * loop.lead, loop.alpha], [1.0, 0.0, 0.0])
    if loop.delay > 0:
        num, den = control.pade(loop.delay, loop.pade_order)
        H = H * control.tf(num, den)
    return H


@dataclass(frozen=True)
class Prediction:
    """A predicted limit cycle (None fields: the describing function predicts none)."""

    sigma_amplitude: float | None
    amplitude: float | None  # of the angle error, rad
    omega: float | None  # rad/s
    intersections: list
    response: control.DescribingFunctionResponse

    @property
    def period(self) -> float | None:
        return None if self.omega is None else 2 * math.pi / self.omega


def _omega(loop: Loop, points: int = 1500) -> np.ndarray:
    return np.logspace(math.log10(loop.omega_max) - 4, math.log10(loop.omega_max), points)


def predict(loop: Loop, F, amplitudes: np.ndarray) -> Prediction:
    """The limit cycle the describing function predicts for ``F`` on ``loop``."""
    H = linear_part(loop)
    A = np.asarray(amplitudes, dtype=float)
    N = control.describing_function(F, A)
    A = A[np.isfinite(N) & (np.abs(N) > 0)]  # e.g. below a hysteresis width: no first harmonic
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        resp = control.describing_function_response(H, F, A, omega=_omega(loop), warn_nyquist=False)
    found = sorted(
        (float(w), float(a)) for a, w in resp.intersections if 0 < w <= loop.omega_max * (1 + 1e-9) and a > 0
    )
    if not found:
        return Prediction(None, None, None, [], resp)
    w, a = found[0]
    return Prediction(a, a / abs(1 + 1j * w * loop.lead), w, [(a, w) for w, a in found], resp)


def gain_balance(loop: Loop, F, amplitude: float) -> float | None:
    """The frequency (rad/s) at which ``|H(j omega) N(A)| = 1`` for an angle-error amplitude.

    Harmonic balance on the magnitude alone: the frequency the describing
    function gives an oscillation of the measured amplitude when the phase
    condition has no solution (a law of the angle error alone on a delayed
    double integrator: the loop lags more than 180 deg at every frequency, so
    no amplitude is fixed by the law -- the oscillation grows until something
    else limits it).  None when no frequency up to ``omega_max`` balances.
    """
    H = linear_part(loop)

    def excess(w: float) -> float:
        a_sigma = amplitude * abs(1 + 1j * w * loop.lead)
        N = complex(np.ravel(control.describing_function(F, a_sigma))[0])
        gain = abs(complex(H(1j * w))) * abs(N)
        return math.log(gain) if math.isfinite(gain) and gain > 0 else -50.0

    lo, hi = loop.omega_max * 1e-4, loop.omega_max
    try:
        if excess(lo) < 0 or excess(hi) > 0:
            return None
        return float(scipy.optimize.brentq(excess, lo, hi, xtol=1e-9 * hi))
    except (ValueError, ZeroDivisionError):
        return None


def simulate_loop(
    alpha: float, lead: float, delay_steps: int, F, h: float, t_end: float, e0: float
) -> tuple[np.ndarray, np.ndarray]:
    """The sampled loop itself, simulated with python-control: time (s) and angle error (rad).

    A discrete-time :func:`control.nlsys` at the step ``h``: the exact
    zero-order-hold discretisation (:func:`control.c2d`) of ``e'' = -alpha u``,
    the law ``u_k = F(e_k + T de/dt_k)`` evaluated every step (``F`` may keep a
    state, as a relay with hysteresis does) and applied ``delay_steps`` steps
    later, from rest at ``e0``.
    """
    n = int(delay_steps)
    plant = control.c2d(control.ss([[0, 1], [0, 0]], [[0], [-alpha]], [[1, 0]], [[0]]), h, "zoh")
    Ad, Bd = np.asarray(plant.A), np.asarray(plant.B).ravel()

    def update(t, x, u, params):  # x = [e, de/dt, the last n commands, newest first]
        command = float(F(x[0] + lead * x[1]))
        if n == 0:
            return Ad @ x[:2] + Bd * command
        return np.concatenate([Ad @ x[:2] + Bd * x[-1], [command], x[2:-1]])

    loop = control.nlsys(update, None, states=2 + n, inputs=0, outputs=2 + n, dt=h)
    t = np.arange(0.0, t_end, h)
    x0 = np.zeros(2 + n)
    x0[0] = e0
    x0[2:] = float(F(e0))
    return t, np.asarray(control.input_output_response(loop, t, 0, x0).states[0])
