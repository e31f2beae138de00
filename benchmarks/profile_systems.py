"""Per-system cost per 1 ms tick of a scenario's simulation.

By default from timers around every Python callback of the diagram's systems (``_system_timers``:
each system's own time, without the upstream calculations its input ports trigger); what is left
of the wall time is the plant's contact simulation, the loggers and Drake's framework in C++.
With ``--cprofile``, from a cProfile run instead: every Python function's own time charged to the
subsystem whose module (``dcm_drake/systems/``, or ``dcm_drake/control/`` for the whole-body
controller) it was called from, nearest first, split over its callers by the time spent through
each; cProfile charges each Python call a few microseconds, so there the Python rows read several
times high (use it to find what is dear inside a system), and it prints the top functions.

    python benchmarks/profile_systems.py [--scenario walk_push_lateral] [--start 4.0] [--seconds 2.5]
        [--robot humanoid] [--logged] [--cprofile] [--out FILE]

``--logged`` runs ``dcm_drake.simulate``'s diagram with its loggers (what ``run`` does) instead of
the bare walking diagram.
"""

import argparse
import cProfile
import os
import pstats
import time
import sys
from pathlib import Path

from pydrake.systems.analysis import Simulator

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _system_timers  # noqa: E402
import dcm_drake
from dcm_drake.diagram import build_walking_diagram
from dcm_drake.scenarios import load_scenario
from dcm_drake.simulation import build_simulation

PACKAGE = Path(dcm_drake.__file__).resolve().parent
#: Module file (relative to the package) -> the subsystem it belongs to.
OWNERS = {
    "systems/whole_body_controller.py": "whole_body_controller",
    "control/qp.py": "whole_body_controller",
    "control/kernels.py": "whole_body_controller",
    "systems/sensor.py": "sensor",
    "systems/planner.py": "planner",
    "systems/step_adjuster.py": "step_adjuster",
    "systems/centroidal.py": "estimator",
    "systems/dcm_tracking.py": "dcm_tracking",
    "systems/pushes.py": "pushes",
    "systems/disturbance_observer.py": "disturbance_observer",
    "simulation.py": "simulation (loggers, fall check)",
}
PLANT = "plant + Drake framework (C++)"


def _owner_of(func):
    filename = func[0]
    try:
        relative = Path(filename).resolve().relative_to(PACKAGE).as_posix()
    except (ValueError, OSError):
        return None
    return OWNERS.get(relative)


def attribute(stats: pstats.Stats) -> dict:
    """{subsystem: seconds}: every function's own time charged to its nearest owning subsystem."""
    table = stats.stats  # func -> (cc, nc, tt, ct, callers{caller: (cc, nc, tt, ct)})
    shares = {}

    def share(func, visiting=()):
        if func in shares:
            return shares[func]
        owner = _owner_of(func)
        if owner is not None:
            result = {owner: 1.0}
        else:
            callers = table.get(func, (0, 0, 0.0, 0.0, {}))[4]
            total = sum(edge[3] for edge in callers.values())
            result = {}
            for caller, edge in callers.items():
                if caller in visiting or total <= 0.0:
                    continue
                for name, fraction in share(caller, visiting + (func,)).items():
                    result[name] = result.get(name, 0.0) + fraction * edge[3] / total
        if not visiting:
            shares[func] = result
        return result

    seconds = {}
    for func, (_, _, tt, _, _) in table.items():
        if func[2].startswith("<method 'AdvanceTo'") or "AdvanceTo" in func[2]:
            seconds[PLANT] = seconds.get(PLANT, 0.0) + tt
            continue
        parts = share(func)
        if not parts:
            seconds["other Python"] = seconds.get("other Python", 0.0) + tt
        for name, fraction in parts.items():
            seconds[name] = seconds.get(name, 0.0) + fraction * tt
    return seconds


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", default="walk_push_lateral")
    parser.add_argument("--robot", default=None)
    parser.add_argument("--start", type=float, default=4.0, help="simulated time to reach untimed [s]")
    parser.add_argument("--seconds", type=float, default=2.5, help="simulated seconds timed")
    parser.add_argument("--logged", action="store_true", help="run with simulate()'s loggers")
    parser.add_argument("--cprofile", action="store_true", help="cProfile instead of callback timers")
    parser.add_argument("--out", help="also write the table to this file")
    args = parser.parse_args()

    if not args.cprofile:
        _system_timers.install()
    scenario = load_scenario(args.scenario, robot=args.robot)
    if args.logged:
        simulator = build_simulation(scenario).simulator
    else:
        simulator = Simulator(build_walking_diagram(scenario))
    simulator.Initialize()
    simulator.AdvanceTo(args.start)
    _system_timers.reset()
    profile = cProfile.Profile() if args.cprofile else None
    start, cpu_start = time.perf_counter(), time.thread_time()
    if profile:
        profile.enable()
    simulator.AdvanceTo(args.start + args.seconds)
    if profile:
        profile.disable()
    wall, cpu = time.perf_counter() - start, time.thread_time() - cpu_start
    if profile:
        stats = pstats.Stats(profile)
        seconds = attribute(stats)
    else:
        seconds = _system_timers.by_name()
        seconds[PLANT] = cpu - sum(seconds.values())
    ticks = args.seconds / 1e-3
    how = "cProfile, wall time" if profile else "callback timers, CPU time"
    total = wall if profile else cpu
    lines = [f"{args.scenario} ({scenario.robot}{', logged' if args.logged else ''}), simulated "
             f"{args.start:g}-{args.start + args.seconds:g} s, {how}: {wall / args.seconds:.3f} s wall, "
             f"{cpu / args.seconds:.3f} s CPU per simulated s (load average {os.getloadavg()[0]:.1f})",
             f"| {'system':32s} | per tick [us] | share |", f"|{'-' * 34}|---------------|-------|"]
    for name, value in sorted(seconds.items(), key=lambda item: -item[1]):
        if value > 0.0:
            lines.append(f"| {name:32s} | {value / ticks * 1e6:13.0f} | {value / total:5.0%} |")
    lines.append(f"| {'total':32s} | {total / ticks * 1e6:13.0f} |  100% |")
    text = "\n".join(lines)
    print(text)
    if profile:
        stats.sort_stats("tottime").print_stats(25)
    if args.out:
        Path(args.out).write_text(text + "\n")


if __name__ == "__main__":
    main()
