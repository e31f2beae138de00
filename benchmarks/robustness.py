"""Robustness margins: how far each factor alone (mass error both ways, torso CoM offset forward
and back, each sensor noise, latency, low friction) can be pushed before ``walk_forward`` or
``walk_push_lateral`` fails, by bisection on Dask (:mod:`dcm_drake.margins`), per robot.

    python benchmarks/robustness.py [--robots humanoid talos] [--iterations 5] [--workers N]
        [--scheduler ADDRESS] [--out benchmarks/results/robustness] [--report FILE]

Prints one table per robot: the largest amount that both scenarios survived, the smallest that
failed (and which scenario), and the resolution; writes ``runs.csv`` (one row per simulation)
and the report. Resumes from the records in ``--out``.
"""

import argparse
import datetime
import os
import subprocess
import sys
from pathlib import Path

from dcm_drake.margins import run_margins, standard_factors
from dcm_drake.scenarios import load_scenario
from dcm_drake.sweep_output import write_csv

SCENARIOS = ("walk_forward", "walk_push_lateral")


def described(factor, amount) -> str:
    """An amount as the field's value (mass 1.10, friction 0.45, ...)."""
    if amount is None:
        return "-"
    (value,) = factor.values(amount).values()
    if isinstance(value, list):
        value = next(v for v in value if v)  if any(value) else 0.0
    return f"{value:g}"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robots", nargs="+", default=["humanoid", "talos"])
    p.add_argument("--iterations", type=int, default=5)
    p.add_argument("--workers", type=int)
    p.add_argument("--scheduler")
    p.add_argument("--out", default="benchmarks/results/robustness")
    p.add_argument("--report", default="benchmarks/results/robustness.txt")
    args = p.parse_args()
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    lines = [f"# python benchmarks/robustness.py {' '.join(sys.argv[1:])}",
             f"# {datetime.datetime.now().isoformat(timespec='seconds')}, commit {commit}, {os.cpu_count()} cores",
             f"# each factor alone; a value passes when {' and '.join(SCENARIOS)} both survive"]
    all_rows = []
    for robot in args.robots:
        scenarios = [load_scenario(name, robot) for name in SCENARIOS]
        factors = standard_factors(args.iterations)
        margins, rows, wall = run_margins(scenarios, factors, out_dir=Path(args.out) / robot, workers=args.workers,
                                          scheduler=args.scheduler)
        all_rows += [{"robot": robot, **row} for row in rows]
        lines += ["", f"## {robot} ({wall / 60:.1f} min wall, {len(rows)} simulations)",
                  f"{'factor':30s} {'field':38s} {'survives':>9s} {'fails':>9s} {'resolution':>10s}  fails first"]
        for factor, margin in zip(factors, margins):
            (field,) = factor.fields
            resolution = factor.high / 2 ** factor.iterations if not factor.integer else 1.0
            first = ", ".join(margin.failed_scenarios) or ("none up to the range's end" if margin.failed is None else "")
            if margin.error:
                first = f"ERROR {margin.error}"
            lines.append(f"{factor.name:30s} {field:38s} {described(factor, margin.survived):>9s}"
                         f" {described(factor, margin.failed):>9s} {resolution:10.3g}  {first}")
    Path(args.report).parent.mkdir(parents=True, exist_ok=True)
    Path(args.report).write_text("\n".join(lines) + "\n")
    columns = sorted({key for row in all_rows for key in row}, key=lambda k: (k not in ("robot", "factor", "amount", "scenario"), k))
    write_csv(Path(args.out) / "runs.csv", columns, all_rows)
    print("\n".join(lines))
    print(f"wrote {args.report} and {args.out}/runs.csv")


if __name__ == "__main__":
    main()
