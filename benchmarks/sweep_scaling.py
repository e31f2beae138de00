"""Dask scaling of the push envelope: the same envelope on a LocalCluster of 1 worker, then of 2,
back to back in one process; both wall times, the machine's load averages before and after each,
whether the two tables are identical, and how the envelope compares with the reference table
(``benchmarks/results/push_envelope_2026-12-13.txt``, the pre-Dask script's 5-step bisection).

    python benchmarks/sweep_scaling.py [--angles 0 90] [--phases 0.2 0.5 0.8] [--iterations 5]
        [--report benchmarks/results/sweep_scaling.txt] [--out benchmarks/results/push_envelope]

The 2-worker run's tables and plot go to ``--out`` (as ``push_envelope.py`` writes them).
"""

import datetime
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from push_envelope import LIP_COLUMNS, parser, print_table, spec_from, with_lip_bound

from dcm_drake.sweep import run_sweep
from dcm_drake.sweep_output import write_csv, write_outputs

REFERENCE = Path(__file__).resolve().parent / "results" / "push_envelope_2026-12-13.txt"


def load_average() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def reference_table() -> dict:
    """(direction, phase, adjust) -> (N s, smaller fell or None) from the reference text table."""
    table = {}
    for line in REFERENCE.read_text().splitlines():
        fields = line.split()
        if len(fields) == 8 and fields[2] in ("True", "False"):
            fell = None if fields[7] == "-" else float(fields[7])
            table[(round(float(fields[0])), float(fields[1]), fields[2] == "True")] = (float(fields[3]), fell)
    return table


def comparison(result) -> list:
    """Lines comparing each envelope row with the reference's."""
    reference, resolution = reference_table(), result.envelope[0]["resolution_N_s"]
    lines, within = [], 0
    for row in result.envelope:
        key = (round(row["direction_deg"]), row["phase"], row["step_adjustment"])
        if key not in reference or row["max_survived_N_s"] is None:
            lines.append(f"  {key}: {'not in the reference' if key not in reference else 'ERROR ' + str(row['error'])}")
            continue
        old, new = reference[key][0], row["max_survived_N_s"]
        ok = abs(new - old) <= resolution + 0.05  # the reference is printed to 0.1 N s
        within += ok
        lines.append(f"  dir {key[0]:3d} phase {key[1]:.1f} adjust {key[2]!s:5}: now {new:5.1f}, reference {old:5.1f}"
                     f"  {'ok' if ok else 'DIFFERS by more than the resolution'}")
    return [f"envelope vs reference: {within} of {len(result.envelope)} rows within the resolution {resolution:.2f} N s", *lines]


def _busy(result) -> float:
    """Sum of the simulations' own wall times [s]: over the sweep's wall time, the mean number of
    workers busy (below the worker count: scheduling gaps; longer tasks: CPU shared with others)."""
    return sum(row["wall_time_s"] for row in result.runs)


def timed_run(spec, workers):
    out = Path(tempfile.mkdtemp(prefix=f"sweep_scaling_{workers}w_"))  # fresh: nothing to resume
    before = load_average()
    result = run_sweep(spec, out_dir=out, workers=workers, dashboard_address=None)
    return result, out, before, load_average()


def main():
    p = parser()
    p.add_argument("--report", default="benchmarks/results/sweep_scaling.txt")
    args = p.parse_args()
    spec = spec_from(args)
    started = datetime.datetime.now().isoformat(timespec="seconds")
    one, one_dir, one_before, one_after = timed_run(spec, 1)
    two, two_dir, two_before, two_after = timed_run(spec, 2)
    same = [{k: v for k, v in r.items() if k != "wall_time_s"} for r in one.runs] == [
        {k: v for k, v in r.items() if k != "wall_time_s"} for r in two.runs
    ]
    commit = subprocess.run(["git", "-C", str(REFERENCE.parent), "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    lines = [
        f"# python benchmarks/sweep_scaling.py {' '.join(sys.argv[1:])}",
        f"# started {started}, commit {commit}, {os.cpu_count()} cores (machine shared with other sessions)",
        f"directions {spec.push.directions_deg} x phases {spec.push.phases} x step adjustment {spec.grid['step_adjustment']},"
        f" {spec.push.bisect.iterations}-step bisection + checks {spec.push.bisect.check}: {len(one.runs)} runs",
        f"1 worker : {one.wall_time_s:7.1f} s wall ({one.simulated} simulated); load averages (1, 5, 15 min) before {one_before}, after {one_after}",
        f"2 workers: {two.wall_time_s:7.1f} s wall ({two.simulated} simulated); load averages before {two_before}, after {two_after}",
        f"ratio 2 workers / 1 worker: {two.wall_time_s / one.wall_time_s:.3f}",
        *(f"{n} worker(s): mean task wall time {busy / len(r.runs):.1f} s, tasks in flight on average (sum of task"
          f" wall times / wall time) {busy / r.wall_time_s:.2f}" for n, r, busy in ((1, one, _busy(one)), (2, two, _busy(two)))),
        f"tables of 1 and 2 workers identical (all fields but wall time): {same}",
        *comparison(two),
    ]
    Path(args.report).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    rows = with_lip_bound(two, args.robot)
    print_table(rows, two.envelope[0]["resolution_N_s"])
    write_outputs(two, args.out)
    write_csv(f"{args.out}/envelope_vs_lip.csv", LIP_COLUMNS, rows)
    shutil.copy(two_dir / "records.jsonl", f"{args.out}/records.jsonl")
    print(f"wrote {args.report} and {args.out}/")
    for directory in (one_dir, two_dir):
        shutil.rmtree(directory)


if __name__ == "__main__":
    main()
