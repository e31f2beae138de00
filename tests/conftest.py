"""Shared test helpers: an RK4 integrator, independent of the closed forms under test."""

import numpy as np


def rk4(f, y0, t0, t1, steps):
    """Integrates ``y' = f(t, y)`` from ``t0`` to ``t1`` (t1 < t0 integrates backwards in time).

    Returns the times and the states, shape (steps + 1,) and (steps + 1, dim).
    """
    times = np.linspace(t0, t1, steps + 1)
    h = (t1 - t0) / steps
    ys = [np.asarray(y0, dtype=float)]
    for t in times[:-1]:
        y = ys[-1]
        k1 = f(t, y)
        k2 = f(t + h / 2, y + h / 2 * k1)
        k3 = f(t + h / 2, y + h / 2 * k2)
        k4 = f(t + h, y + h * k3)
        ys.append(y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4))
    return times, np.array(ys)
