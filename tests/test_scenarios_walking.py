"""Walking scenarios in simulation, judged on the plant's own state and the logged signals."""

import numpy as np
import pytest

from dcm_drake.scenarios import Scenario, WalkingConfig, load_scenario
from dcm_drake.simulation import simulate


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


FLOORS = {"vrp_cmd": 1e-5, "contact_force_cmd": 0.05, "joint_torques": 0.01}  # m, N, N m per tick


def test_the_jump_detector_finds_a_jump():
    t = np.linspace(0, 1, 1001)
    smooth = 0.2 * np.column_stack([np.sin(t), np.cos(t), t])  # ~0.3 mm a tick, like a walking VRP
    window = np.ones(t.size, bool)
    assert worst_jump(smooth, window, 1e-5) < 2.0
    jumped = smooth.copy()
    jumped[500:, 0] += 0.005  # a 5 mm step
    assert worst_jump(jumped, window, 1e-5) > 10.0


@pytest.fixture(scope="module")
def short_walk():
    walking = WalkingConfig(n_steps=3, step_length=0.2, start_s=0.5)
    return simulate(Scenario(name="short_walk", duration_s=6.5, walking=walking))


def test_starting_and_stopping_cause_no_jumps(short_walk):
    """Around the start and the end of walking, the commanded VRP, contact forces and torques
    change per tick by no more than they do while walking smoothly in the middle."""
    result = short_walk
    assert not result.fell
    plan, t = result.plan, result.times
    start = result.scenario.walking.start_s
    first_swing = next(p for p in plan.contact_schedule if p.swing_side)
    last_swing = [p for p in plan.contact_schedule if p.swing_side][-1]
    windows = {
        "start": (t > start - 0.2) & (t < start + first_swing.start_s - 0.05),
        "stop": (t > start + last_swing.end_s + 0.05) & (t < start + plan.duration + 0.5),
    }
    for name, floor in FLOORS.items():
        for label, window in windows.items():
            ratio = worst_jump(result.logs[name], window, floor)
            assert ratio < 4.0, (name, label, ratio)
    # and the commanded VRP moves less than 2 mm a tick (2 m/s) there
    change = per_tick_change(result.logs["vrp_cmd"])
    assert change[(windows["start"] | windows["stop"])[1:]].max() < 2e-3
