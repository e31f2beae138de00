"""What each robustness factor of the issue costs: ``walk_forward`` and ``walk_push_lateral`` with
each factor alone (mass +-10 %, torso CoM 3 cm forward, friction 0.5, the noises, 2 ticks of
latency) and all together, on Dask, with the tracking measured on the robot's own state.

    python benchmarks/robustness_factors.py [--robot humanoid] [--workers N] [--scheduler ADDRESS]
        [--report benchmarks/results/robustness_factors.txt]
        [--set FIELD=VALUE ...]   (e.g. --set controller.observer_vertical_gain=0: without the
                                   vertical observer, to see what it buys)

The factors are those of ``tests/test_robustness.py``.
"""

import argparse
import datetime
import json
import os
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from test_robustness import ALL, FACTORS  # noqa: E402  (the same factors as the tests)

from dcm_drake.fieldpath import with_fields  # noqa: E402
from dcm_drake.scenarios import load_scenario  # noqa: E402
from dcm_drake.sweep import connect, run_point  # noqa: E402

SCENARIOS = ("walk_forward", "walk_push_lateral")


def scenario_with(name, robot, fields):
    return with_fields(load_scenario(name, robot), fields)


def cell(value, scale=1.0, digits=2):
    return "-" if value is None else f"{value * scale:.{digits}f}"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", default="humanoid")
    p.add_argument("--workers", type=int)
    p.add_argument("--scheduler")
    p.add_argument("--set", nargs="*", default=[], metavar="FIELD=VALUE", help="also set these (JSON values)")
    p.add_argument("--report", default="benchmarks/results/robustness_factors.txt")
    args = p.parse_args()
    extra = {k: json.loads(v) for k, v in (item.split("=", 1) for item in args.set)}
    cases = {"none": {}, **FACTORS, **ALL}
    points = [(label, name) for label in cases for name in SCENARIOS]
    with connect(scheduler=args.scheduler, workers=args.workers, dashboard_address=None) as client:
        futures = [client.submit(run_point, scenario_with(name, args.robot, {**cases[label], **extra}), None,
                                 pure=False) for label, name in points]
        records = client.gather(futures)
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    lines = [f"# python benchmarks/robustness_factors.py {' '.join(sys.argv[1:])}",
             f"# {datetime.datetime.now().isoformat(timespec='seconds')}, commit {commit}, {os.cpu_count()} cores;"
             f" robot {args.robot}; on the robot's own state: DCM RMS against the tracked reference, landing, slip",
             f"{'factor':24s} {'scenario':18s} {'result':>10s} {'walked m':>8s} {'DCM RMS cm':>10s}"
             f" {'landing max cm':>14s} {'slip max mm':>11s} {'QP fail':>7s}"]
    for (label, name), r in zip(points, records):
        result = r["error"] or ("survived" if r["survived"] else f"FELL {r['fall_time_s']:.2f}s")
        lines.append(f"{label:24s} {name:18s} {result:>10s} {cell(r['distance_m']):>8s} {cell(r['dcm_rms_m'], 100):>10s}"
                     f" {cell(r['landing_error_max_m'], 100):>14s} {cell(r['max_slip_m'], 1000):>11s}"
                     f" {r['qp_failures'] if r['qp_failures'] is not None else '-':>7}")
    Path(args.report).parent.mkdir(parents=True, exist_ok=True)
    Path(args.report).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
