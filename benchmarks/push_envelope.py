"""The push-recovery envelope: the largest impulse survived while walking, by bisection on Dask.

A thin caller of :func:`dcm_drake.sweep.envelope_spec` / :func:`dcm_drake.sweep.run_sweep` (the
same as ``python -m dcm_drake envelope``) that adds, per row, the impulse in N s/kg and as a
fraction of the LIP capturability bound of METHOD.md section I (``J_max = m d_1 / b``, Koolen et
al. 2012), computed for our model's own step limits and timing. Writes into ``--out``: the
sweep's ``runs.csv``, ``envelope.csv``, ``envelope.png`` and ``envelope_vs_lip.csv``.

    python benchmarks/push_envelope.py [--robot humanoid] [--directions 8 | --angles 0 90] [--phases 0.2 0.5 0.8]
        [--iterations 5] [--workers N | --scheduler ADDRESS] [--out benchmarks/results/push_envelope]
"""

import argparse
import math
from pathlib import Path

from dcm_drake.method.walking_plan import FootstepLimits
from dcm_drake.robot import RobotInfo, robot_info
from dcm_drake.sweep import Bisection, envelope_spec, run_sweep
from dcm_drake.scenarios import resolve_for_robot
from dcm_drake.sweep_output import write_csv, write_outputs

LIP_COLUMNS = ("step_adjustment", "direction_deg", "phase", "max_survived_N_s", "N_s_per_kg", "lip_bound_N_s", "fraction",
               "smaller_fell_N_s", "error")


def lip_bound(robot: RobotInfo, b, step_time, limits: FootstepLimits, angle):
    """``J_max = m d_1 / b``, ``d_1 = r_max + l_max e^(-step_time / b)`` along ``angle``, for a left
    swing (stance right): towards -y the left foot cannot step (no crossing: it lands at least
    ``min_width_m`` to the left of the stance foot), so there ``l_max = 0``. ``r_max``: how far
    the stance (right) sole's support box reaches from its centre along ``angle``."""
    c, s = abs(math.cos(angle)), abs(math.sin(angle))
    outline = robot.feet["right"].outline
    half_length, half_width = (outline.max(axis=0) - outline.min(axis=0)) / 2.0
    r_max = min(half_length / max(c, 1e-9), half_width / max(s, 1e-9))
    lateral_reach = limits.max_width_m if math.sin(angle) >= -1e-9 else 0.0
    l_max = min((limits.max_forward_m if math.cos(angle) >= 0 else limits.max_backward_m) / max(c, 1e-9),
                lateral_reach / max(s, 1e-9))
    return robot.mass * (r_max + l_max * math.exp(-step_time / b)) / b


def with_lip_bound(result, robot_name: str) -> list:
    """The envelope rows with N s/kg, the LIP bound and the fraction of it, for the robot."""
    robot = robot_info(robot_name)
    scenario = resolve_for_robot(result.spec.scenario, robot_name)
    rows = []
    for row in result.envelope:
        bound = lip_bound(robot, scenario.controller.b, (1.0 - row["phase"]) * scenario.walking.single_support_s,
                          robot.description.reach, math.radians(row["direction_deg"]))
        survived = row["max_survived_N_s"]
        rows.append({**row, "lip_bound_N_s": bound, "N_s_per_kg": None if survived is None else survived / robot.mass,
                     "fraction": None if survived is None else survived / bound})
    return rows


def print_table(rows, resolution) -> None:
    print(f"largest survived impulse (0.1 s at the pelvis, left single support), resolution {resolution:.2f} N s")
    print("'smaller fell': the smallest checked fraction of the result that fell (survival is not monotonic), '-': none")
    print(f"{'dir [deg]':>9} {'phase':>5} {'adjust':>7} {'N s':>6} {'N s/kg':>7} {'LIP bound N s':>13} {'fraction':>8} {'smaller fell':>12}")
    for r in rows:
        fell = "-" if r["smaller_fell_N_s"] is None else f"{r['smaller_fell_N_s']:.1f}"
        if r["error"]:
            print(f"{r['direction_deg']:9.0f} {r['phase']:5.2f} {str(r['step_adjustment']):>7} ERROR {r['error']}")
            continue
        print(f"{r['direction_deg']:9.0f} {r['phase']:5.2f} {str(r['step_adjustment']):>7} {r['max_survived_N_s']:6.1f} "
              f"{r['N_s_per_kg']:7.3f} {r['lip_bound_N_s']:13.1f} {r['fraction']:8.2f} {fell:>12}")


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--robot", default="humanoid", help="built-in robot name or description YAML")
    p.add_argument("--directions", type=int, default=8, help="evenly spaced push directions")
    p.add_argument("--angles", type=float, nargs="+", help="explicit directions [deg] instead")
    p.add_argument("--phases", type=float, nargs="+", default=[0.2, 0.5, 0.8])
    p.add_argument("--iterations", type=int, default=5)
    p.add_argument("--check", type=float, nargs="*", default=[0.5, 0.75, 0.9])
    p.add_argument("--workers", type=int, help="LocalCluster workers (default: one per core)")
    p.add_argument("--scheduler", help="an existing Dask scheduler's address")
    p.add_argument("--out", help="output directory (default benchmarks/results/push_envelope[_ROBOT])")
    return p


def spec_from(args):
    return envelope_spec(robot=args.robot, directions=args.directions, phases=args.phases, angles_deg=args.angles,
                         bisect=Bisection(iterations=args.iterations, check=list(args.check)))


def main():
    args = parser().parse_args()
    if args.out is None:
        suffix = "" if args.robot == "humanoid" else f"_{Path(args.robot).stem}"
        args.out = f"benchmarks/results/push_envelope{suffix}"
    result = run_sweep(spec_from(args), out_dir=args.out, workers=args.workers, scheduler=args.scheduler)
    rows = with_lip_bound(result, args.robot)
    print_table(rows, result.envelope[0]["resolution_N_s"])
    for path in write_outputs(result, args.out):
        print(f"wrote {path}")
    write_csv(f"{args.out}/envelope_vs_lip.csv", LIP_COLUMNS, rows)
    print(f"wrote {args.out}/envelope_vs_lip.csv; {result.simulated} simulated, {result.wall_time_s:.0f} s wall")


if __name__ == "__main__":
    main()
