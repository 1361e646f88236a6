"""plant.optimal: t_optimal against a brute-force minimum-time search on the double integrator.

Brute force: on a grid of time steps delta, the fewest steps N for which *some* command
sequence |u_k| <= u_max (held over each step; not only bang-bang ones) takes x'' = u from rest
at 0 to rest at the target -- a linear-programming feasibility problem (scipy) on the exact
zero-order-hold discretisation, bisected over N.  The continuous minimum time lies in
[(N - 2) delta, N delta].
"""

import math

import numpy as np
import pytest
from scipy.optimize import linprog

from astrobaby.plant.optimal import t_optimal


def reachable(target: float, u_max: float, n: int, delta: float) -> bool:
    """Whether n held commands within +-u_max bring x'' = u from rest at 0 to rest at target."""
    k = np.arange(n)
    # exact effect of command k held over [k delta, (k + 1) delta] on x and x' at n delta
    position = delta**2 * (n - k - 0.5)
    velocity = np.full(n, delta)
    res = linprog(
        np.zeros(n),
        A_eq=np.vstack([position, velocity]),
        b_eq=[target, 0.0],
        bounds=[(-u_max, u_max)] * n,
        method="highs",
    )
    return res.status == 0


def brute_force_time(target: float, u_max: float, delta: float) -> float:
    lo, hi = 1, 2
    while not reachable(target, u_max, hi, delta):
        lo, hi = hi, hi * 2
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if reachable(target, u_max, mid, delta) else (mid, hi)
    return hi * delta


@pytest.mark.parametrize("target, u_max", [(0.3, 0.2), (math.pi, 0.2), (1.0, 2.5), (12.0, 0.4), (2.0, 0.05)])
def test_rest_to_rest_minimum_time_is_two_sqrt_of_distance_over_acceleration(target, u_max):
    formula = t_optimal(0.0, target, 1.0, u_max)  # the translation term alone
    delta = formula / 400
    brute = brute_force_time(target, u_max, delta)
    assert formula <= brute + 1e-9 and brute <= formula + 2 * delta, (formula, brute)


@pytest.mark.parametrize("theta, alpha, d, a", [(math.pi / 2, 0.2, 10.0, 0.4), (0.5, 0.1, 3.0, 0.2)])
def test_turn_then_thrust_is_the_sum_of_the_two_minimum_times(theta, alpha, d, a):
    formula = t_optimal(theta, d, alpha, a)
    delta = formula / 800
    brute = brute_force_time(theta, alpha, delta) + brute_force_time(d, a, delta)
    assert formula <= brute + 1e-9 and brute <= formula + 4 * delta, (formula, brute)
