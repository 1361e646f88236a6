"""analysis.describing: the describing-function prediction against simulated limit cycles.

The known case: a relay (ideal, or with hysteresis) switching on sigma = e + T de/dt,
a double integrator e'' = -alpha u and a delay -- not the learner.  The loop is
simulated with python-control (``simulate_loop``: a discrete-time ``nlsys`` stepping the
exact zero-order-hold discretisation of the double integrator at a fine step h, the
relay sampled at h, the delay as a line of N = delay / h held commands; its
continuous equivalent delay is delay + h/2), and the predicted amplitude of e and
frequency must lie within 15 % of the simulated ones.
"""

import numpy as np
import pytest

from astrobaby.analysis.describing import Loop, MeasuredLaw, gain_balance, predict, relay, simulate_loop


def simulate(alpha: float, lead: float, delay: float, width: float, h: float, t_end: float):
    """Amplitude of e (half its peak-to-peak) and angular frequency of the settled limit cycle."""
    t, e = simulate_loop(alpha, lead, int(round(delay / h)), relay(1.0, width), h, t_end, 0.3)
    settled = t > t_end / 2
    es, ts = e[settled], t[settled]
    up = np.flatnonzero(np.diff(np.sign(es)) > 0)
    return (es.max() - es.min()) / 2, 2 * np.pi / np.mean(np.diff(ts[up]))


@pytest.mark.parametrize(
    "alpha, lead, delay, width",
    [
        (0.2, 1.0, 0.3, 0.0),  # ideal relay
        (1.0, 0.5, 0.1, 0.0),
        (0.2, 1.0, 0.3, 0.01),  # relay with hysteresis
        (0.2, 2.0, 0.3, 0.02),
    ],
)
def test_describing_function_predicts_the_simulated_limit_cycle(alpha, lead, delay, width):
    h = delay / 20
    amplitude, omega = simulate(alpha, lead, delay, width, h, 60.0)
    p = predict(Loop(alpha, delay + h / 2, lead, np.pi / h), relay(1.0, width), np.logspace(-4, 1, 120))
    assert p.amplitude is not None, "a limit cycle is predicted"
    assert p.amplitude == pytest.approx(amplitude, rel=0.15)
    assert p.omega == pytest.approx(omega, rel=0.15)


def test_a_relay_on_the_error_alone_has_no_limit_cycle_on_a_delayed_double_integrator():
    """Without lead the loop lags more than 180 deg everywhere: no intersection; the gain balance
    at a given amplitude is the undelayed relay oscillator's frequency sqrt(alpha 4 / (pi a))."""
    loop = Loop(0.2, 0.1, 0.0, np.pi / 0.2)
    assert predict(loop, relay(1.0, 0.0), np.logspace(-3, 1, 80)).omega is None
    w = gain_balance(loop, relay(1.0, 0.0), 1.5)
    assert w == pytest.approx(np.sqrt(0.2 * 4 / (np.pi * 1.5)), rel=1e-3)


def test_a_measured_law_that_is_a_relay_gives_the_relay_prediction():
    """The table form of an ideal relay (steep interpolation) predicts what the relay predicts."""
    loop = Loop(0.2, 0.3, 1.0, np.pi / 0.015)
    table = MeasuredLaw([-10, -1e-6, 1e-6, 10], [-1, -1, 1, 1])
    A = np.logspace(-3, 0, 60)
    a, b = predict(loop, table, A), predict(loop, relay(1.0, 0.0), A)
    assert a.amplitude == pytest.approx(b.amplitude, rel=0.02)
    assert a.omega == pytest.approx(b.omega, rel=0.02)
