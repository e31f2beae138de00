"""Shared test helpers: an RK4 integrator (independent of the closed forms under test) and a jump
detector for logged signals."""

import contextlib
import os
import signal
import subprocess
import sys

import numpy as np
from hypothesis import settings

# Property tests draw the same examples on every run (CI included): a failure is reproducible.
settings.register_profile("deterministic", derandomize=True, database=None)
settings.load_profile("deterministic")

# The whole-body QP's numba kernels (and, through the package, the planner's) compile on their
# first import in a fresh checkout (about ten seconds) and are cached: do it once here, so the CLI
# processes the tests start (which wait on timeouts) find them compiled.
import dcm_drake.control.kernels  # noqa: E402,F401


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


def per_tick_change(signal):
    return np.linalg.norm(np.diff(signal, axis=0), axis=1)


def worst_jump(signal, window, floor, half_width=10):
    """Largest ratio of a per-tick change to the median change of its +-10-tick neighbourhood
    (plus ``floor``, the size of a negligible change): ~1 for smooth motion, >> 1 at a jump."""
    change = per_tick_change(signal)
    ratios = []
    for k in np.flatnonzero(window[1:]):
        neighbourhood = np.r_[change[max(k - half_width, 0) : k], change[k + 1 : k + 1 + half_width]]
        ratios.append(change[k] / (np.median(neighbourhood) + floor))
    return max(ratios)


class ScenarioRuns:
    """Simulates each built-in scenario once per robot, on first use (a module-scoped fixture
    holds one)."""

    def __init__(self):
        self._results = {}

    def __call__(self, name, robot=None):
        if (name, robot) not in self._results:
            from dcm_drake.scenarios import load_scenario
            from dcm_drake.simulation import simulate

            self._results[name, robot] = simulate(load_scenario(name, robot=robot))
        return self._results[name, robot]


def needs_robot_data():
    """Skip marker for tests of the robots from example-robot-data (the ``robots`` extra)."""
    import importlib.metadata

    import pytest

    try:
        importlib.metadata.distribution("example-robot-data")
        missing = False
    except importlib.metadata.PackageNotFoundError:
        missing = True
    return pytest.mark.skipif(missing, reason="example-robot-data is not installed (pip install 'dcm_drake[robots]')")


@contextlib.contextmanager
def cli_process(*args):
    """``python -m dcm_drake ARGS`` with unbuffered, merged text output in ``.stdout``; killed if
    still running when the block ends, its pipe closed."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    # Ctrl-C (SIGINT) as from a terminal: pytest run as a background job of a non-interactive
    # shell ignores SIGINT, and a child would inherit that (Python then installs no handler).
    process = subprocess.Popen([sys.executable, "-m", "dcm_drake", *args],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
                               preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        yield process
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
        process.stdout.close()
