"""The push-recovery envelope: the largest impulse survived while walking, by bisection.

For pushes at the pelvis (0.1 s of constant force) in several horizontal directions and at
several phases of a left single support (stance right), with and without step adjustment, it
finds the largest survived impulse and prints it in N s, N s/kg and as a fraction of the LIP
capturability bound of METHOD.md section I (``J_max = m d_1 / b``, Koolen et al. 2012), computed for
our model's own step limits and timing. Writes a polar plot.

    python benchmarks/push_envelope.py [--directions 8] [--phases 0.2 0.5 0.8] [--iterations 6]
        [--jobs 2] [--png push_envelope.png]
"""

import argparse
import math
import multiprocessing
import sys
import time


from dcm_drake.method.walking_plan import FootstepLimits
from dcm_drake.robot import HUMANOID
from dcm_drake.scenarios import load_scenario
from dcm_drake.simulation import simulate

PUSH_S = 0.1
MAX_IMPULSE = 60.0  # N s, the bisection's upper end (assumed fatal)


def survives(args) -> bool:
    angle, phase, impulse, adjust = args
    scenario = load_scenario("walk_push_lateral")
    scenario.step_adjustment = adjust
    swing_start = scenario.walking.start_s + scenario.walking.initial_transfer_s + 3 * (
        scenario.walking.single_support_s + scenario.walking.double_support_s
    )  # the 4th single support: a left swing
    push = scenario.pushes[0]
    push.start_s = swing_start + phase * scenario.walking.single_support_s
    push.force_N = [impulse / PUSH_S * math.cos(angle), impulse / PUSH_S * math.sin(angle), 0.0]
    return not simulate(scenario, duration_s=push.start_s + 3.0).fell


def lip_bound(mass, b, step_time, limits: FootstepLimits, angle):
    """``J_max = m d_1 / b``, ``d_1 = r_max + l_max e^(-step_time / b)`` along ``angle``, for a left
    swing (stance right): towards -y the left foot cannot step (no crossing: it lands at least
    ``min_width_m`` to the left of the stance foot), so there ``l_max = 0``."""
    c, s = abs(math.cos(angle)), abs(math.sin(angle))
    r_max = min(HUMANOID.sole_half_length / max(c, 1e-9), HUMANOID.sole_half_width / max(s, 1e-9))
    lateral_reach = limits.max_width_m if math.sin(angle) >= -1e-9 else 0.0
    l_max = min((limits.max_forward_m if math.cos(angle) >= 0 else limits.max_backward_m) / max(c, 1e-9),
                lateral_reach / max(s, 1e-9))
    return mass * (r_max + l_max * math.exp(-step_time / b)) / b


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--directions", type=int, default=8, help="evenly spaced push directions")
    parser.add_argument("--angles", type=float, nargs="*", help="explicit directions [deg] instead")
    parser.add_argument("--phases", type=float, nargs="+", default=[0.2, 0.5, 0.8])
    parser.add_argument("--iterations", type=int, default=6)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--png", default="push_envelope.png")
    parser.add_argument("--check", type=float, nargs="*", default=[0.5, 0.75, 0.9],
                        help="after the bisection, also try these fractions of each result (survival "
                             "need not be monotonic in the impulse); the smallest that fell is printed")
    args = parser.parse_args()
    angles = [math.radians(a) for a in args.angles] if args.angles else [2 * math.pi * k / args.directions for k in range(args.directions)]
    scenario = load_scenario("walk_push_lateral")
    mass, b = 75.6, scenario.controller.b
    cases = [(a, p, adjust) for a in angles for p in args.phases for adjust in (True, False)]
    lo, hi = {c: 0.0 for c in cases}, {c: MAX_IMPULSE for c in cases}
    start = time.perf_counter()
    with multiprocessing.Pool(args.jobs) as pool:
        for it in range(args.iterations):
            trials = [(a, p, 0.5 * (lo[(a, p, adj)] + hi[(a, p, adj)]), adj) for a, p, adj in cases]
            for (a, p, impulse, adj), ok in zip(trials, pool.map(survives, trials)):
                (lo if ok else hi)[(a, p, adj)] = impulse
            print(f"  bisection {it + 1}/{args.iterations} done ({time.perf_counter() - start:.0f} s)", file=sys.stderr)
        checks = [(a, p, f * lo[(a, p, adj)], adj) for a, p, adj in cases for f in args.check if lo[(a, p, adj)] > 0]
        failed = {}
        for (a, p, impulse, adj), ok in zip(checks, pool.map(survives, checks)):
            if not ok:
                failed[(a, p, adj)] = min(impulse, failed.get((a, p, adj), math.inf))
        print(f"  checks of smaller pushes done ({time.perf_counter() - start:.0f} s)", file=sys.stderr)
    print(f"largest survived impulse (0.1 s at the pelvis, left single support), resolution {MAX_IMPULSE / 2**args.iterations:.1f} N s")
    print(f"'smaller fell': the smallest of {args.check} x the result that fell (survival is not monotonic), '-': none")
    print(f"{'dir [deg]':>9} {'phase':>5} {'adjust':>7} {'N s':>6} {'N s/kg':>7} {'LIP bound N s':>13} {'fraction':>8} {'smaller fell':>12}")
    for a, p, adj in cases:
        bound = lip_bound(mass, b, (1.0 - p) * scenario.walking.single_support_s, FootstepLimits(), a)
        fell = f"{failed[(a, p, adj)]:.1f}" if (a, p, adj) in failed else "-"
        print(f"{math.degrees(a):9.0f} {p:5.2f} {str(adj):>7} {lo[(a, p, adj)]:6.1f} {lo[(a, p, adj)] / mass:7.3f} "
              f"{bound:13.1f} {lo[(a, p, adj)] / bound:8.2f} {fell:>12}")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=(6, 6))
        ax = fig.add_subplot(projection="polar")
        for p in args.phases:
            for adj, style in ((True, "-o"), (False, "--x")):
                values = [lo[(a, p, adj)] for a in angles]
                ax.plot(angles + angles[:1], values + values[:1], style, label=f"phase {p:.1f}, adjust {adj}")
        ax.set_title("survived impulse [N s] by push direction")
        ax.legend(fontsize=7, loc="lower left")
        fig.savefig(args.png, dpi=100)
        print(f"wrote {args.png}")
    except ImportError:
        pass


if __name__ == "__main__":
    main()
