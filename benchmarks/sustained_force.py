"""The largest sustained force survived, with and without the disturbance observer, by bisection.

Standing: a force at the pelvis ramped from zero over 6 s and held 4 s, in 4 horizontal
directions. Walking: the lateral force of ``walk_sustained_lateral``. Prints the survived force as a
fraction of the body weight, side by side.

    python benchmarks/sustained_force.py [--iterations 5] [--jobs 2]
"""

import argparse
import math
import multiprocessing
import sys
import time

from dcm_drake.scenarios import Push, load_scenario
from dcm_drake.simulation import simulate

WEIGHT = 75.6 * 9.81  # N
MAX_FRACTION = 0.6


def survives(args) -> bool:
    case, fraction, observer = args
    if case == "walk_lateral":
        scenario = load_scenario("walk_sustained_lateral")
        scenario.pushes[0].force_N = [0.0, fraction * WEIGHT, 0.0]
        duration = scenario.duration_s
    else:
        angle = math.radians(float(case))
        scenario = load_scenario("stand_sustained_push")
        force = fraction * WEIGHT
        scenario.pushes = [Push("pelvis", 1.0, 16.0, [force * math.cos(angle), force * math.sin(angle), 0.0], 6.0)]
        duration = 11.0  # to the end of the 4 s hold
    scenario.disturbance_observer = observer
    return not simulate(scenario, duration_s=duration).fell


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--iterations", type=int, default=5)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--cases", nargs="+", default=["0", "90", "180", "270", "walk_lateral"],
                        help="standing push directions [deg] and/or walk_lateral")
    args = parser.parse_args()
    cases = [(c, obs) for c in args.cases for obs in (True, False)]
    lo, hi = {c: 0.0 for c in cases}, {c: MAX_FRACTION for c in cases}
    start = time.perf_counter()
    with multiprocessing.Pool(args.jobs) as pool:
        for it in range(args.iterations):
            trials = [(c, 0.5 * (lo[(c, o)] + hi[(c, o)]), o) for c, o in cases]
            for (c, fraction, o), ok in zip(trials, pool.map(survives, trials)):
                (lo if ok else hi)[(c, o)] = fraction
            print(f"  bisection {it + 1}/{args.iterations} done ({time.perf_counter() - start:.0f} s)", file=sys.stderr)
    print(f"largest sustained force survived, fraction of body weight (resolution {MAX_FRACTION / 2**args.iterations:.3f})")
    print(f"{'case':>14} {'with observer':>14} {'without':>8}")
    for c in args.cases:
        label = f"stand {c} deg" if c != "walk_lateral" else c
        print(f"{label:>14} {lo[(c, True)]:14.3f} {lo[(c, False)]:8.3f}")


if __name__ == "__main__":
    main()
