"""Simulate the humanoid's scenarios.

  python -m dcm_drake list
  python -m dcm_drake run SCENARIO [--duration S] [--record FILE.html] [--log FILE.npz] [--plot FILE.png]
  python -m dcm_drake run SCENARIO --meshcat [--no-wait]

SCENARIO is a built-in name (see list) or the path of a YAML file (./my_scenario.yaml: anything
with a directory or a suffix is a file, never a built-in name).

Exit status: 0 done, 1 the robot fell, 2 bad usage or input (a one-line message says what and
where), 3 an internal error. --debug shows the traceback of any error.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import sys
import time
import traceback
from pathlib import Path

import numpy as np

from dcm_drake._version import __version__
from dcm_drake.sweep_cli import add_sweep_commands


EXIT_FELL, EXIT_USAGE, EXIT_INTERNAL, EXIT_INTERRUPTED = 1, 2, 3, 130


class UsageError(Exception):
    """Bad usage or input: printed as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    """argparse, with its errors as one line (and the exit status 2) instead of the usage block."""

    def error(self, message):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


@dataclasses.dataclass
class Command:
    """A subcommand: ``configure(parser)`` adds its arguments, ``handler(args) -> exit status``."""

    name: str
    help: str
    configure: object
    handler: object


COMMANDS: dict[str, Command] = {}


def add_command(name: str, help: str, configure, handler) -> None:
    """Registers a subcommand; it gets ``--debug`` and the shared error handling of :func:`main`."""
    COMMANDS[name] = Command(name, help, configure, handler)


# -- argument types ---------------------------------------------------------------------------------
def positive_seconds(text: str) -> float:
    """argparse type: a positive, finite number of seconds."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number of seconds, got {text!r}") from None
    if not (math.isfinite(value) and value > 0.0):
        raise argparse.ArgumentTypeError(f"must be positive and finite, got {text!r}")
    return value


#: Output options: the suffixes each may have.
OUTPUTS = {"record": (".html",), "log": (".npz",), "plot": (".png", ".pdf", ".svg")}


def check_output_path(option: str, path: str, suffixes) -> Path:
    """Raises UsageError unless ``path`` can be written: checked before simulating, so a bad path
    never costs the run."""
    target = Path(path)
    if target.suffix.lower() not in suffixes:
        raise UsageError(f"--{option} {path}: the file name must end in {' or '.join(suffixes)}")
    if target.is_dir():
        raise UsageError(f"--{option} {path}: is a directory, not a file")
    parent = target.parent
    if not parent.is_dir():
        raise UsageError(f"--{option} {path}: the directory {parent} does not exist")
    if not os.access(parent, os.W_OK) or (target.exists() and not os.access(target, os.W_OK)):
        raise UsageError(f"--{option} {path}: not writable")
    return target


# -- list -----------------------------------------------------------------------------------------
def scenario_lines() -> list[str]:
    """One line per built-in scenario: its name and description."""
    from dcm_drake.scenarios import builtin_scenarios, load_scenario

    names = builtin_scenarios()
    width = max(map(len, names))
    return [f"  {name:<{width}}  {load_scenario(name).description}" for name in names]


def list_command(args) -> int:
    from dcm_drake.robots import builtin_robots, load_robot_description

    print("scenarios (python -m dcm_drake run NAME):")
    print("\n".join(scenario_lines()))
    print("robots (--robot NAME):")
    for name in builtin_robots():
        description = load_robot_description(name)
        extra = f"  (needs {description.requires})" if description.requires else ""
        print(f"  {name:22s} {description.model.rsplit('/', 1)[-1]}{extra}")
    return 0


def _configure_list(parser) -> None:
    pass


# -- run ------------------------------------------------------------------------------------------
class _Progress:
    """Progress on one line, rewritten in place; :meth:`finish` ends the line so that what follows
    (the summary, a fall) starts on its own."""

    def __init__(self, stream):
        self._stream, self._start, self._open = stream, time.perf_counter(), False

    def __call__(self, t, duration):
        wall = time.perf_counter() - self._start
        self._stream.write(f"\r  simulated {t:6.2f} / {duration:.2f} s  (real-time factor {t / max(wall, 1e-9):4.2f}x)")
        self._stream.flush()
        self._open = True

    def finish(self):
        if self._open:
            self._stream.write("\n")
            self._stream.flush()
            self._open = False


def plot_result(result, path) -> None:
    """A plot like the paper's Fig. 2: measured and reference DCM, VRP reference and command, per
    axis, with footstep touchdowns (dotted) and pushes (shaded)."""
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


def _check_run_arguments(args) -> dict:
    """Every check that can fail before the simulation: the output paths and their libraries."""
    outputs = {name: check_output_path(name, getattr(args, name), suffixes)
               for name, suffixes in OUTPUTS.items() if getattr(args, name)}
    if args.meshcat and outputs:
        raise UsageError("--meshcat runs a live session; --record, --log and --plot are for runs without it")
    if args.no_wait and not args.meshcat:
        raise UsageError("--no-wait goes with --meshcat")
    if "plot" in outputs:
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            raise UsageError("--plot needs matplotlib: python -m pip install 'dcm_drake[plot]'") from None
    return outputs


def load_checked_scenario(source: str, robot: str | None = None):
    """The scenario of a built-in name or a file, resolved for ``robot`` (default: its own), built
    once so that what only the diagram can check (body names, reachable footsteps) is reported
    before the run, naming the source."""
    from dcm_drake.diagram import build_walking_diagram
    from dcm_drake.scenarios import ScenarioError, load_scenario

    scenario = load_scenario(source, robot=robot)
    try:
        build_walking_diagram(scenario)
    except ValueError as error:
        raise ScenarioError(f"{source}: {error}") from None
    return scenario


def _write_outputs(result, outputs: dict, meshcat) -> int:
    """Writes each requested output; one that fails does not stop the others. Returns 0, or 2 if
    one could not be written."""
    from dcm_drake.systems.meshcat_overlay import add_legend

    writers = {
        "log": ("log", lambda path: np.savez_compressed(path, times=result.times, **result.logs)),
        "record": ("Meshcat recording", lambda path: path.write_text(
            add_legend(meshcat.StaticHtml(), result.scenario.name, result.scenario.disturbance_observer))),
        "plot": ("plot", lambda path: plot_result(result, path)),
    }
    status = 0
    for name, path in outputs.items():
        what, write = writers[name]
        try:
            write(path)
            print(f"wrote {what} {path}")
        except Exception as error:  # noqa: BLE001 -- each output on its own
            print(f"error: could not write the {what} {path}: {error}", file=sys.stderr)
            status = EXIT_USAGE
    return status


def run_command(args) -> int:
    from pydrake.geometry import StartMeshcat

    outputs = _check_run_arguments(args)
    scenario = load_checked_scenario(args.scenario, args.robot)
    duration = args.duration or scenario.duration_s
    if args.meshcat:
        return _run_live(scenario, duration, StartMeshcat(), wait=not args.no_wait)
    from dcm_drake.simulation import simulate

    meshcat = StartMeshcat() if "record" in outputs else None
    print(f"running {scenario.name} on {scenario.robot} for {duration:g} s")
    progress = _Progress(sys.stderr)
    result = simulate(scenario, duration_s=duration, meshcat=meshcat, progress=progress, record=meshcat is not None)
    progress.finish()
    print(result.summary())
    written = _write_outputs(result, outputs, meshcat)
    if result.interrupted:
        return EXIT_INTERRUPTED
    return EXIT_FELL if result.fell else written


def _run_live(scenario, duration, meshcat, wait) -> int:
    from dcm_drake.live import LiveSession
    from dcm_drake.systems.meshcat_overlay import legend_entries

    print(f"live session of {scenario.name} ({duration:g} s) at {meshcat.web_url()}", flush=True)
    print("overlay: " + "; ".join(text for _, text in legend_entries(scenario.disturbance_observer)))
    try:
        fell = LiveSession(scenario, meshcat, duration_s=duration).run(wait=wait)
    except KeyboardInterrupt:
        print("\nstopped")
        return 0
    return EXIT_FELL if fell and not wait else 0


def _configure_run(parser) -> None:
    parser.add_argument("scenario", help="built-in scenario name, or a YAML file's path")
    parser.add_argument("--robot", metavar="NAME|PATH", default=None,
                        help="the robot: a built-in name (see list) or a robot description YAML's path"
                             " (default: the scenario's, humanoid for the built-in ones)")
    parser.add_argument("--duration", type=positive_seconds, default=None, metavar="S",
                        help="simulated seconds, positive (default: the scenario's)")
    parser.add_argument("--meshcat", action="store_true",
                        help="a live session in Meshcat at real time, with controls on the page (it prints the URL);"
                             " it keeps serving after the end until Ctrl-C")
    parser.add_argument("--no-wait", action="store_true", help="with --meshcat: exit when the scenario ends")
    parser.add_argument("--record", metavar="FILE.html", help="write a self-contained Meshcat recording, with a legend")
    parser.add_argument("--log", metavar="FILE.npz", help="write the logged signals")
    parser.add_argument("--plot", metavar="FILE.png", help="write a DCM/VRP plot like the paper's Fig. 2 (.png, .pdf, .svg)")


add_command("run", "simulate a scenario", _configure_run, run_command)
add_command("list", "list the built-in scenarios with their descriptions", _configure_list, list_command)


# -- main -----------------------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--debug", action="store_true", help="show the traceback of an error")
    parser = _Parser(prog="python -m dcm_drake", description=__doc__, parents=[common],
                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS.values():
        sub = commands.add_parser(command.name, help=command.help, description=command.help, parents=[common])
        command.configure(sub)
        sub.set_defaults(handler=command.handler)
    add_sweep_commands(commands, parents=[common])
    return parser


def _exit_status(error: BaseException) -> tuple[int, str]:
    """The exit status and one-line message for an error out of a command."""
    from dcm_drake.scenarios import ScenarioError

    if isinstance(error, (UsageError, ScenarioError, ValueError)):
        return EXIT_USAGE, f"error: {error}"
    if isinstance(error, OSError):  # a missing or unreadable file
        return EXIT_USAGE, f"error: {error}"
    first_line = (str(error).strip().splitlines() or [""])[0]
    return EXIT_INTERNAL, f"internal error: {type(error).__name__}: {first_line} (--debug shows the traceback)"


def main(argv=None) -> int:
    """The command line; returns the exit status. Every error of every command is reported here:
    one line, no traceback unless ``--debug``."""
    args = build_parser().parse_args(argv)
    try:
        return args.handler(args)
    except KeyboardInterrupt:
        print("\ninterrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as error:  # noqa: BLE001 -- the one place errors become messages
        status, message = _exit_status(error)
        if args.debug:
            traceback.print_exc()
        print(message, file=sys.stderr)
        return status
