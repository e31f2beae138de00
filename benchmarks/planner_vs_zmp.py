"""Plans one 10-step walk with our closed-form DCM planner and with Drake's ZmpPlanner.

Both plan from the same footsteps in the same process; prints the median times and their ratio;
then ``plan_walk(10, step_length=0.25)`` (footsteps, reach checks and plan from the walk's
parameters) against ``ZmpPlanner.Plan`` alone on a ready ZMP spline (the issue's measure),
and our per-tick cost of evaluating vrp, dcm and dcm_dot at one time (what a 1 kHz loop calls).

    python benchmarks/planner_vs_zmp.py [--repeats 200]
"""

import argparse
import logging
import sys
from pathlib import Path

import numpy as np
from pydrake.planning import ZmpPlanner
from pydrake.trajectories import PiecewisePolynomial

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import interleaved_medians, median_seconds  # noqa: E402

from dcm_drake import plan_from_footsteps, plan_walk  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=2000)
    args = parser.parse_args()
    # ZmpPlanner warns on every Plan() that the spline does not end "stationary" (it checks the
    # ZMP's end derivatives to a tolerance our cubic meets only approximately); silence the noise.
    logging.getLogger("drake").setLevel(logging.ERROR)

    reference = plan_walk(10, step_length=0.25)
    footsteps, feet = reference.footsteps, reference.initial_feet
    height = reference.dz_vrp

    def ours():
        return plan_from_footsteps(footsteps, feet["left"], feet["right"], reference.timing, height, order=5)

    # Drake's side starts from the same footsteps: the ZMP knots (double support centred between
    # the feet, then each stance sole's centre through single support, as in our VRP plan but without
    # D1-D3), joined by a C2 cubic spline with zero end velocities; ZmpPlanner.Plan then solves its
    # LQR preview problem for the CoM.
    timing = reference.timing
    x0 = np.zeros(4)

    def zmp_spline():
        stances = [feet["left" if footsteps[0].side == "right" else "right"], *footsteps[:-1]]
        centre = 0.5 * (feet["left"].position[:2] + feet["right"].position[:2])
        points, durations = [centre], [timing.initial_transfer_s]
        for stance in stances:
            points += [stance.position[:2], stance.position[:2]]
            durations += [timing.single_support_s, timing.double_support_s]
        final = {**feet, **{step.side: step for step in footsteps[-2:]}}
        points.append(0.5 * (final["left"].position[:2] + final["right"].position[:2]))
        durations[-1] = timing.final_transfer_s
        knots = np.concatenate(([0.0], np.cumsum(durations)))
        return PiecewisePolynomial.CubicWithContinuousSecondDerivatives(
            knots, np.array(points).T, np.zeros(2), np.zeros(2)
        )

    def drake_zmp():
        planner = ZmpPlanner()
        planner.Plan(zmp_spline(), x0, height)
        return planner

    spline = zmp_spline()

    def drake_plan_only():  # ZmpPlanner.Plan on a ready ZMP spline
        planner = ZmpPlanner()
        planner.Plan(spline, x0, height)
        return planner

    def our_walk():  # the whole walk from its parameters: footsteps, checks, plan
        return plan_walk(10, step_length=0.25)

    n_phases = reference.trajectory.n_phases
    print(f"10-step walk ({n_phases} phases), from footsteps, median of {args.repeats} runs [ms]:")
    print("                                  back-to-back (warm)   interleaved (a, b, a, b: colder)")
    warm = [median_seconds(fn, args.repeats) for fn in (ours, drake_zmp)]
    cold = interleaved_medians([ours, drake_zmp], args.repeats)
    for name, w, c in zip(("dcm_drake plan_from_footsteps", "Drake ZmpPlanner + its spline"), warm, cold):
        print(f"  {name:30s}  {w * 1e3:8.3f}              {c * 1e3:8.3f}")
    print(f"  {'ratio ZmpPlanner / ours':30s}  {warm[1] / warm[0]:8.1f} x            {cold[1] / cold[0]:8.1f} x")
    walk = [median_seconds(fn, args.repeats) for fn in (our_walk, drake_plan_only)]
    walk_cold = interleaved_medians([our_walk, drake_plan_only], args.repeats)
    print("plan_walk(10, step_length=0.25) against ZmpPlanner.Plan alone (its ZMP spline made beforehand):")
    for name, w, c in zip(("dcm_drake plan_walk", "Drake ZmpPlanner.Plan"), walk, walk_cold):
        print(f"  {name:30s}  {w * 1e3:8.3f}              {c * 1e3:8.3f}")
    print(f"  {'ratio ZmpPlanner.Plan / plan_walk':30s}  {walk[1] / walk[0]:5.1f} x            "
          f"{walk_cold[1] / walk_cold[0]:8.1f} x")

    traj = ours().trajectory
    times = np.random.default_rng(0).uniform(0.0, traj.duration, 1000).tolist()
    it = iter(times * 100)

    def tick():
        t = next(it)
        traj.vrp(t)
        traj.dcm(t)
        traj.dcm_dot(t)

    per_tick = median_seconds(tick, 20000)
    one_call = median_seconds(lambda: traj.evaluate(1.234), 20000)
    baseline = median_seconds(lambda: np.zeros(3) + np.ones(3), 20000)
    print("per-tick evaluation at one time (median):")
    print(f"  vrp(t) + dcm(t) + dcm_dot(t)  : {per_tick * 1e6:8.2f} us")
    print(f"  evaluate(t) (all three)       : {one_call * 1e6:8.2f} us")
    print(f"  (baseline: one numpy 3-vector add: {baseline * 1e6:.2f} us; ratio {per_tick / baseline:.0f} x)")


if __name__ == "__main__":
    main()
