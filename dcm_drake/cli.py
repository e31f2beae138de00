"""Command line: ``python -m dcm_drake run SCENARIO [--duration S] [--meshcat] [--record FILE.html]
[--log FILE.npz] [--plot FILE.png]``.

SCENARIO is a built-in name (``python -m dcm_drake list``) or a YAML file.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from dcm_drake.sweep_cli import add_sweep_commands


def _progress(stream):
    start = time.perf_counter()

    def report(t, duration):
        wall = time.perf_counter() - start
        stream.write(f"\r  simulated {t:6.2f} / {duration:.2f} s  (real-time factor {t / max(wall, 1e-9):4.2f}x)")
        stream.flush()
        if t >= duration:
            stream.write("\n")

    return report


def plot_result(result, path) -> None:
    """A PNG like the paper's Fig. 2: measured and reference DCM, VRP reference and command, per axis,
    with footstep touchdowns (dotted) and pushes (shaded)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t, logs = result.times, result.logs
    fig, axes = plt.subplots(2, 1, figsize=(11, 6.5), sharex=True)
    for k, ax in enumerate(axes):
        ax.plot(t, logs["vrp_cmd"][:, k], color="tab:green", lw=0.8, label="VRP commanded")
        ax.plot(t, logs["vrp_ref"][:, k], color="tab:green", ls="--", lw=1.0, label="VRP reference")
        ax.plot(t, logs["dcm"][:, k], color="tab:red", lw=1.2, label="DCM measured")
        ax.plot(t, logs["dcm_ref"][:, k], color="k", ls="--", lw=1.0, label="DCM reference")
        if "dcm_adj" in logs:  # step adjustment: the adapted reference (33) the law tracks
            ax.plot(t, logs["dcm_adj"][:, k], color="tab:purple", ls=":", lw=1.2, label="DCM adapted")
        ax.plot(t, logs["com"][:, k], color="tab:blue", lw=0.8, label="CoM")
        for phase in result.plan.contact_schedule:
            if phase.swing_target is not None:
                ax.axvline(result.scenario.walking.start_s + phase.end_s, color="0.6", ls=":", lw=0.8)
        for push in result.scenario.pushes:
            ax.axvspan(push.start_s, push.start_s + push.duration_s, color="orange", alpha=0.3)
        ax.set_ylabel(f"{'xy'[k]} [m]")
    axes[0].legend(loc="upper left", fontsize=8, ncol=3)
    axes[0].set_title(f"{result.scenario.name}: dotted = touchdowns, shaded = pushes")
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run(args) -> int:
    from dcm_drake.scenarios import load_scenario
    from dcm_drake.simulation import simulate

    scenario = load_scenario(args.scenario)
    meshcat = None
    if args.meshcat or args.record:
        from pydrake.geometry import StartMeshcat

        meshcat = StartMeshcat()
    print(f"running {scenario.name} for {args.duration or scenario.duration_s:g} s")
    result = simulate(
        scenario, duration_s=args.duration, meshcat=meshcat, progress=_progress(sys.stderr), record=bool(args.record)
    )
    print(result.summary())
    if args.record:
        Path(args.record).write_text(meshcat.StaticHtml())
        print(f"wrote Meshcat recording {args.record}")
    if args.log:
        np.savez_compressed(args.log, times=result.times, **result.logs)
        print(f"wrote log {args.log}")
    if args.plot:
        plot_result(result, args.plot)
        print(f"wrote plot {args.plot}")
    return 1 if result.fell else 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m dcm_drake", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    run_parser = commands.add_parser("run", help="simulate a scenario")
    run_parser.add_argument("scenario", help="built-in scenario name or YAML file")
    run_parser.add_argument("--duration", type=float, default=None, help="simulated seconds (default: the scenario's)")
    run_parser.add_argument("--meshcat", action="store_true", help="show in Meshcat (http://localhost:7000)")
    run_parser.add_argument("--record", metavar="FILE.html", help="write a self-contained Meshcat recording")
    run_parser.add_argument("--log", metavar="FILE.npz", help="write the logged signals")
    run_parser.add_argument("--plot", metavar="FILE.png", help="write a DCM/VRP plot (like the paper's Fig. 2)")
    commands.add_parser("list", help="list the built-in scenarios")
    add_sweep_commands(commands)
    args = parser.parse_args(argv)
    if hasattr(args, "handler"):  # sweep, envelope
        return args.handler(args)
    if args.command == "list":
        from dcm_drake.scenarios import builtin_scenarios

        print("\n".join(builtin_scenarios()))
        return 0
    return run(args)
