"""Wall time per simulated second of scenario diagrams, next to the bare plant in the same run.

The baseline is the bare plant holding the same standing pose with Drake's built-in joint PD (no
Python in the loop): the ratio shows what our planner + DCM law + whole-body QP cost on top of
Drake's contact simulation. Each line gives the wall time and the process's CPU time per
simulated second and both ratios to the baseline: on a machine shared with other simulations the
wall clock also counts the waits for a core, so the CPU-time ratio is the steadier one (on an idle
machine the two agree). Then the cost per 1 ms tick of each subsystem (CPU time of its Python
callbacks, less the upstream calculations they trigger; ``_system_timers``), and what is left:
the plant, SceneGraph and Drake's framework in C++.

The timers cost about a microsecond a callback, 4 % of a tick in all (measured), so they are
not in the diagrams the ratios time: each scenario is built twice, before the timers are
installed (for the times and ratios) and after (for the per-tick breakdown, run in the same
rounds; its own ratio is printed beside it as "timed").

    python benchmarks/realtime.py [--robot humanoid] [--seconds 2] [--repeats 3]
        [--scenarios stand walk_forward walk_push_lateral]

Each round runs the baseline and then every scenario from its initial state; the table gives
medians over the rounds, and each ratio is the median of the ratios within a round.
"""

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

from pydrake.systems.analysis import Simulator

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _system_timers  # noqa: E402

from dcm_drake.baseline import pd_standing_diagram  # noqa: E402
from dcm_drake.diagram import CONTROL_PERIOD, build_walking_diagram  # noqa: E402
from dcm_drake.scenarios import load_scenario  # noqa: E402

PLANT = "plant + framework (C++)"


def costs_per_sim_second(diagram, seconds, set_initial=None):
    """``(wall, cpu)`` seconds per simulated second of ``diagram`` from its initial state."""
    simulator = Simulator(diagram)
    if set_initial is not None:
        set_initial(simulator.get_mutable_context())
    simulator.Initialize()
    _system_timers.reset()
    start, cpu_start = time.perf_counter(), time.process_time()
    simulator.AdvanceTo(seconds)
    return (time.perf_counter() - start) / seconds, (time.process_time() - cpu_start) / seconds


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=2.0, help="simulated seconds per run")
    parser.add_argument("--repeats", type=int, default=3, help="rounds of (baseline, each scenario)")
    parser.add_argument("--scenarios", nargs="+", default=["stand", "walk_forward", "walk_push_lateral"])
    parser.add_argument("--robot", default="humanoid", help="built-in robot name or description YAML")
    args = parser.parse_args()
    pd, plant, _, q0 = pd_standing_diagram(args.robot)

    def build_all():
        return {name: build_walking_diagram(load_scenario(name, robot=args.robot)) for name in args.scenarios}

    diagrams = build_all()  # (no timers: the times and ratios)
    _system_timers.install()
    timed_diagrams = build_all()  # (timers: the per-tick breakdown)
    # Rounds of (baseline, scenario, scenario, ...): the machine's speed drifts (other processes),
    # so each quantity is the median over rounds and each ratio is taken within a round.
    costs = {name: [] for name in ["baseline", *args.scenarios]}
    timed_costs = {name: [] for name in args.scenarios}
    per_tick = {name: {} for name in args.scenarios}
    ticks = args.seconds / CONTROL_PERIOD
    def run_untimed():
        for name, diagram in diagrams.items():
            costs[name].append(costs_per_sim_second(diagram, args.seconds))

    def run_timed():
        for name, diagram in timed_diagrams.items():
            timed_costs[name].append(costs_per_sim_second(diagram, args.seconds))
            seconds = _system_timers.by_name()
            seconds[PLANT] = timed_costs[name][-1][1] * args.seconds - sum(seconds.values())
            for system, value in seconds.items():
                per_tick[name].setdefault(system, []).append(value / ticks)

    for round_ in range(args.repeats):
        costs["baseline"].append(costs_per_sim_second(
            pd, args.seconds, lambda ctx: plant.SetPositions(plant.GetMyContextFromRoot(ctx), q0)))
        # (The two sets in alternating order, round by round: neither always runs first.)
        for run in (run_untimed, run_timed) if round_ % 2 == 0 else (run_timed, run_untimed):
            run()

    def median(values):
        return statistics.median(values)

    base_wall, base_cpu = (median(c[i] for c in costs["baseline"]) for i in (0, 1))
    print(f"{args.robot}: time per simulated second, medians of {args.repeats} rounds of {args.seconds:g} s "
          f"simulated (load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores):")
    print(f"  {'':26s} {'wall':>7s}  {'CPU':>7s}   {'real time':>9s}   {'wall ratio':>10s}  {'CPU ratio':>9s}")
    print(f"  {'bare plant + joint PD':26s} {base_wall:6.3f}s  {base_cpu:6.3f}s   {1 / base_wall:8.2f}x   (baseline)")
    for name in args.scenarios:
        wall, cpu = (median(c[i] for c in costs[name]) for i in (0, 1))
        wall_ratio = median(c[0] / b[0] for c, b in zip(costs[name], costs["baseline"]))
        cpu_ratio = median(c[1] / b[1] for c, b in zip(costs[name], costs["baseline"]))
        timed_ratio = median(c[1] / b[1] for c, b in zip(timed_costs[name], costs["baseline"]))
        print(f"  {name:26s} {wall:6.3f}s  {cpu:6.3f}s   {1 / wall:8.2f}x   {wall_ratio:9.2f}x  {cpu_ratio:8.2f}x"
              f"   (timed: {timed_ratio:.2f}x)")
        parts = sorted(((system, median(v)) for system, v in per_tick[name].items()), key=lambda item: -item[1])
        print("    per tick, timed [us CPU]: " + ", ".join(f"{n} {s * 1e6:.0f}" for n, s in parts if s > 0.0))
    print(f"  (baseline per tick: {base_cpu * CONTROL_PERIOD * 1e6:.0f} us CPU)")


if __name__ == "__main__":
    main()
