"""Wall time per simulated second of scenario diagrams, next to the bare plant in the same run.

The baseline is the bare plant holding the same standing pose with a C++ joint PD (no Python in
the loop): the ratio shows what our planner + DCM law + whole-body QP cost on top of Drake's
contact simulation. Also prints the whole-body controller's and the planner's median tick cost,
timed on fresh states along the simulation.

    python benchmarks/realtime.py [--robot humanoid] [--seconds 3] [--scenarios stand]
"""

import argparse
import statistics
import time

from pydrake.systems.analysis import Simulator

from dcm_drake.baseline import pd_standing_diagram
from dcm_drake.diagram import build_walking_diagram
from dcm_drake.scenarios import load_scenario


def wall_per_sim_second(diagram, seconds, set_initial=None):
    simulator = Simulator(diagram)
    if set_initial is not None:
        set_initial(simulator.get_mutable_context())
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(seconds)
    return (time.perf_counter() - start) / seconds, simulator


def tick_costs(diagram, simulator, names, ticks=400):
    """Median cost [s] of each named subsystem's periodic update, on fresh states of a running sim."""
    context = simulator.get_mutable_context()
    samples = {name: [] for name in names}
    for _ in range(ticks):
        simulator.AdvanceTo(context.get_time() + 1e-3)
        for name in names:
            system = diagram.GetSubsystemByName(name)
            sub_context = system.GetMyContextFromRoot(context)
            start = time.perf_counter()
            system.EvalUniquePeriodicDiscreteUpdate(sub_context)
            samples[name].append(time.perf_counter() - start)
    return {name: statistics.median(values) for name, values in samples.items()}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=3.0, help="simulated seconds per run")
    parser.add_argument("--scenarios", nargs="+", default=["stand", "walk_forward"])
    parser.add_argument("--robot", default="humanoid", help="built-in robot name or description YAML")
    args = parser.parse_args()

    pd, plant, _, q0 = pd_standing_diagram(args.robot)
    base, _ = wall_per_sim_second(
        pd, args.seconds, lambda ctx: plant.SetPositions(plant.GetMyContextFromRoot(ctx), q0)
    )
    print(f"{args.robot}: wall time per simulated second ({args.seconds:g} s simulated each):")
    print(f"  {'bare plant + C++ joint PD':28s} {base:7.3f} s   real-time factor {1 / base:5.2f}x   (baseline)")
    for name in args.scenarios:
        diagram = build_walking_diagram(load_scenario(name, robot=args.robot))
        cost, simulator = wall_per_sim_second(diagram, args.seconds)
        print(f"  {name:28s} {cost:7.3f} s   real-time factor {1 / cost:5.2f}x   {cost / base:5.2f}x the baseline")
        walking = diagram
        ticks = tick_costs(walking, simulator, ["whole_body_controller", "planner"])
        print("    median tick: " + ", ".join(f"{n} {t * 1e6:.0f} us" for n, t in ticks.items()))


if __name__ == "__main__":
    main()
