"""Every built-in scenario on every robot: fell or not, distance, DCM tracking, landing, slip.

    python benchmarks/all_scenarios.py [--robots humanoid talos g1] [--scenarios ...] [--jobs 2]

Prints one row per (robot, scenario); a fall is reported as a fall.
"""

import argparse
import multiprocessing

from dcm_drake.robots import builtin_robots
from dcm_drake.scenarios import builtin_scenarios, load_scenario
from dcm_drake.simulation import simulate


def run(case):
    robot, name = case
    result = simulate(load_scenario(name, robot=robot))
    rms, _ = result.dcm_error("dcm_adj" if "dcm_adj" in result.logs else "dcm_ref")
    landing = result.landing_errors()
    return (robot, name, "FELL at %.2f s" % result.fall_time_s if result.fell else "ok",
            float(((result.logs["com"][-1, :2] - result.logs["com"][0, :2]) ** 2).sum() ** 0.5),
            100 * rms, 1000 * landing.max() if landing.size else float("nan"), 1000 * result.stance_slip(),
            result.realtime_factor)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robots", nargs="+", default=builtin_robots())
    parser.add_argument("--scenarios", nargs="+", default=builtin_scenarios())
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    cases = [(robot, name) for robot in args.robots for name in args.scenarios]
    print(f"{'robot':>9} {'scenario':>22} {'result':>14} {'walked m':>9} {'DCM RMS cm':>10} "
          f"{'landing mm':>10} {'slip mm':>8} {'RT factor':>9}")
    with multiprocessing.Pool(args.jobs) as pool:
        for row in pool.imap(run, cases):
            print("{:>9} {:>22} {:>14} {:9.3f} {:10.2f} {:10.2f} {:8.2f} {:9.2f}".format(*row), flush=True)


if __name__ == "__main__":
    main()
