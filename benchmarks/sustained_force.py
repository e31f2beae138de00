"""The largest sustained force survived, with and without the disturbance observer, by bisection.

Standing: a force at the pelvis ramped from zero over 6 s and held 4 s, in 4 horizontal
directions. Walking: the lateral force of ``walk_sustained_lateral``. Prints the survived force as a
fraction of the body weight, side by side, and the observer's estimate error (largest
``|F_hat - F| / |F|`` over the last 3 s) at 15 % of the weight.

    python benchmarks/sustained_force.py [--robot humanoid] [--iterations 5] [--jobs 2]
"""

import argparse
import math
import multiprocessing
import sys
import time

import numpy as np

from dcm_drake.scenarios import Push, load_scenario
from dcm_drake.simulation import simulate

GRAVITY = 9.81  # m/s^2: a fraction of the weight is that fraction of g per kg
MAX_FRACTION = 0.6


def scenario_for(case, fraction, robot=None):
    """The scenario of ``case`` (a standing push direction in deg, or walk_lateral) at ``fraction``
    of the body weight, on ``robot``, and how long to simulate it."""
    if case == "walk_lateral":
        scenario = load_scenario("walk_sustained_lateral", robot=robot)
        scenario.pushes[0].force_per_kg = [0.0, fraction * GRAVITY, 0.0]
        duration = scenario.duration_s
    else:
        angle = math.radians(float(case))
        scenario = load_scenario("stand_sustained_push", robot=robot)
        per_kg = fraction * GRAVITY
        scenario.pushes = [Push("", 1.0, 16.0, ramp_s=6.0,
                                force_per_kg=[per_kg * math.cos(angle), per_kg * math.sin(angle), 0.0])]
        duration = 11.0  # to the end of the 4 s hold
    return scenario, duration


def survives(args) -> bool:
    case, fraction, observer, robot = args
    scenario, duration = scenario_for(case, fraction, robot)
    scenario.disturbance_observer = observer
    return not simulate(scenario, duration_s=duration).fell


def estimate_error(args) -> float:
    """Largest ``|F_hat - F| / |F|`` over the last 3 s of the hold (NaN if the robot fell)."""
    case, fraction, robot = args
    scenario, duration = scenario_for(case, fraction, robot)
    scenario.disturbance_observer = True
    result = simulate(scenario, duration_s=duration)
    if result.fell:
        return float("nan")
    settled = result.times > duration - 3.0
    applied, estimate = result.logs["push_force"][settled], result.logs["perturbation_force"][settled]
    return float((np.linalg.norm(estimate - applied, axis=1) / np.linalg.norm(applied, axis=1)).max())


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", default=None, help="built-in robot name or description YAML (default: humanoid)")
    parser.add_argument("--iterations", type=int, default=5)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--cases", nargs="+", default=["0", "90", "180", "270", "walk_lateral"],
                        help="standing push directions [deg] and/or walk_lateral")
    parser.add_argument("--error-fraction", type=float, default=0.15,
                        help="force (fraction of the weight) at which the settled estimate error is printed")
    args = parser.parse_args()
    cases = [(c, obs) for c in args.cases for obs in (True, False)]
    lo, hi = {c: 0.0 for c in cases}, {c: MAX_FRACTION for c in cases}
    start = time.perf_counter()
    with multiprocessing.Pool(args.jobs) as pool:
        for it in range(args.iterations):
            trials = [(c, 0.5 * (lo[(c, o)] + hi[(c, o)]), o, args.robot) for c, o in cases]
            for (c, fraction, o, _), ok in zip(trials, pool.map(survives, trials)):
                (lo if ok else hi)[(c, o)] = fraction
            print(f"  bisection {it + 1}/{args.iterations} done ({time.perf_counter() - start:.0f} s)", file=sys.stderr)
    print(f"largest sustained force survived, fraction of body weight (resolution {MAX_FRACTION / 2**args.iterations:.3f})")
    with multiprocessing.Pool(args.jobs) as pool:
        errors = pool.map(estimate_error, [(c, args.error_fraction, args.robot) for c in args.cases])
    print(f"{'case':>14} {'with observer':>14} {'without':>8} {'estimate error at ' + str(args.error_fraction):>24}")
    for c, error in zip(args.cases, errors):
        label = f"stand {c} deg" if c != "walk_lateral" else c
        print(f"{label:>14} {lo[(c, True)]:14.3f} {lo[(c, False)]:8.3f} {100 * error:23.2f}%")


if __name__ == "__main__":
    main()
