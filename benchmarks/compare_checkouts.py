"""Per-system cost per 1 ms tick of one scenario in two checkouts of dcm_drake, in one process.

Both versions' walking diagrams are built in this process (each package imported from its own
checkout in turn) and advance in alternating 50 ms slices of simulated time, so drifts of the
machine's speed hit both alike; each system's CPU time is charged by the callback timers of
``profile_systems.py`` (``_system_timers``), the rest of each version's CPU time is the plant and
Drake's framework. Prints both tables and the ratios. An older checkout is one ``git worktree``
away: ``git worktree add --detach ../old COMMIT``.

    python benchmarks/compare_checkouts.py OLD_CHECKOUT [NEW_CHECKOUT (default: this one)]
        [--scenario stand] [--seconds 6]
"""

import argparse
import sys
import time
from pathlib import Path

from pydrake.systems.analysis import Simulator

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _system_timers  # noqa: E402

PLANT = "plant + framework (C++)"
SLICE_S = 0.05


def _import_from(checkout: Path):
    """``(build_walking_diagram, load_scenario)`` of the package in ``checkout`` (imported afresh)."""
    for name in [name for name in sys.modules if name == "dcm_drake" or name.startswith("dcm_drake.")]:
        del sys.modules[name]
    sys.path.insert(0, str(checkout))
    try:
        import dcm_drake.diagram
        import dcm_drake.scenarios
    finally:
        sys.path.remove(str(checkout))
    if not Path(dcm_drake.__file__).resolve().is_relative_to(checkout.resolve()):
        raise SystemExit(f"{checkout}: dcm_drake was imported from {dcm_drake.__file__} instead")
    return dcm_drake.diagram.build_walking_diagram, dcm_drake.scenarios.load_scenario


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("old", type=Path, help="the other checkout (its repository root)")
    parser.add_argument("new", type=Path, nargs="?", default=Path(__file__).resolve().parent.parent)
    parser.add_argument("--scenario", default="stand")
    parser.add_argument("--seconds", type=float, default=6.0, help="simulated seconds, from 0.2 s")
    args = parser.parse_args()
    _system_timers.install()
    runs = {}
    for label, checkout in (("old", args.old), ("new", args.new)):
        build, load_scenario = _import_from(checkout)
        diagram = build(load_scenario(args.scenario))
        simulator = Simulator(diagram)
        simulator.Initialize()
        simulator.AdvanceTo(0.2)
        names = {id(system): system.get_name() for system in diagram.GetSystems()}
        runs[label] = {"simulator": simulator, "names": names, "cpu": 0.0}
    _system_timers.reset()
    t, slice_index = 0.2, 0
    while t < 0.2 + args.seconds - 1e-9:
        t, slice_index = t + SLICE_S, slice_index + 1
        for label in ("old", "new") if slice_index % 2 else ("new", "old"):  # alternating who goes first
            start = time.thread_time()
            runs[label]["simulator"].AdvanceTo(t)
            runs[label]["cpu"] += time.thread_time() - start
    ticks = args.seconds / 1e-3
    costs = {}
    for label, run in runs.items():
        per_system = {run["names"][key]: spent / ticks * 1e6 for key, (_, spent) in _system_timers.totals.items()
                      if key in run["names"]}
        total = run["cpu"] / ticks * 1e6
        for name, value in {**per_system, PLANT: total - sum(per_system.values()), "total": total}.items():
            costs.setdefault(name, {"old": 0.0, "new": 0.0})[label] = value
    print(f"{args.scenario}: {args.seconds:g} s simulated from 0.2 s, CPU us per 1 ms tick, in one process")
    print(f"  old: {args.old}\n  new: {args.new}")
    print(f"  {'system':28s} {'old':>8s} {'new':>8s}  new/old")
    for name, value in sorted(costs.items(), key=lambda item: (item[0] == "total", -item[1]["old"])):
        if value["old"] or value["new"]:
            ratio = f"{value['new'] / value['old']:.2f}" if value["old"] else "-"
            print(f"  {name:28s} {value['old']:8.1f} {value['new']:8.1f}  {ratio}")


if __name__ == "__main__":
    main()
